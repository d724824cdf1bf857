#pragma once
// texgraph bake with a 3D --size: volumes as OpenVDB files, slice atlases or image stacks.

#include <string>
#include <vector>

#include "graph/program.hpp"
#include "report.hpp"

namespace texgraph::cli {

class GraphCache;

/// The flags of `texgraph bake` that only 3D bakes take ("" or 0: not given).
struct VolumeFlags {
    std::string bounds;       // --bounds x0,y0,z0,x1,y1,z1
    std::string format;       // --volume-format vdb|atlas|stack|dds
    std::string tolerance;    // --vdb-tolerance T
    std::string compression;  // --vdb-compression none|zip|blosc
    bool half = false;        // --vdb-half
    int slab_depth = 0;       // --slab-depth N
};

/// Everything `texgraph bake` parsed, for a 3D bake.
struct VolumeBakeArgs {
    std::string graph;
    std::string size;
    std::string output_path;
    std::string bit_depth;
    std::vector<std::string> outputs;
    int threads = 0;
    bool quiet = false;
    VolumeFlags volume;
    // Mip chains (DDS volume textures only)
    bool mips = false;
    std::string mip_filter = "box";
    std::string mip_mode = "filter";
    std::string wrap;
    std::string dds_format;
    std::string max_memory;                    // --max-memory, "" for the default
    std::vector<ParameterOverride> overrides;  // --set
    std::string report;                        // --report PATH, checked against the outputs
    GraphCache* graphs = nullptr;              // where the program comes from (null: load_graph)
};

/// Whether --size names three dimensions (WxHxD).
bool is_volume_size(const std::string& size);

/// Bakes a volume; returns the exit code (after printing errors). Adds the report's fields
/// of the job to `report` ("width", "height", "depth", and "files" when it succeeded: every
/// file written, as `bake --report` lists a 2D bake's).
int run_volume_bake(const VolumeBakeArgs& args, Json& report);

}  // namespace texgraph::cli
