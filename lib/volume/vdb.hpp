#pragma once
// OpenVDB files. vdb.cpp is the only translation unit of texgraph that includes OpenVDB
// (its headers are slow to compile); everything else goes through this header, whose
// functions reach vdb.cpp through vdb_backend() (vdb_backend.hpp, vdb_files.cpp).
//
// Grids written here follow the voxel convention of docs/architecture.md (lib/bake/): index (i, j, k) maps to
// the centre of voxel (i, j, k) of the bake, lo + (i + 0.5) * (hi - lo) / n per axis. Every grid is a fog
// volume with background 0; voxels within `tolerance` of 0 are inactive.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "image/output_file.hpp"
#include "image/volume.hpp"
#include "volume/volume_file.hpp"

namespace texgraph {

enum class VdbCompression { None, Zip, Blosc };
const char* vdb_compression_name(VdbCompression c);  // "none", "zip", "blosc"
std::optional<VdbCompression> parse_vdb_compression(const std::string& s);

/// One grid of the file: a FloatGrid for 1 channel, a Vec3SGrid for 3.
struct VdbGridSpec {
    std::string name;
    int channels = 1;
};

struct VdbWriteOptions {
    int width = 0, height = 0, depth = 0;            // the whole bake, in voxels
    std::array<double, 6> bounds{0, 0, 0, 1, 1, 1};  // x0, y0, z0, x1, y1, z1
    /// Voxels whose magnitude (largest component for colours) is at most this are made
    /// inactive with the background value 0. 0 keeps every non-zero voxel.
    float tolerance = 0.0f;
    bool half = false;  // store floats as 16-bit halves in the file
    int threads = 0;    // for building leaves; 0: all cores
    VdbCompression compression = VdbCompression::Blosc;
    std::map<std::string, std::string> metadata;  // file-level string metadata
};

struct VdbGridStats {
    std::string name;
    uint64_t active_voxels = 0;
    uint64_t memory_bytes = 0;  // of the sparse tree in memory
};

/// Builds sparse grids from a bake delivered slab by slab, then writes them. Each slab is
/// turned into leaf nodes (in parallel) as it arrives, so memory holds the sparse grids and
/// one slab, never the dense volume. Not thread-safe; add_slab is parallel inside.
class VdbWriter {
public:
    VdbWriter(std::vector<VdbGridSpec> grids, VdbWriteOptions options);
    ~VdbWriter();
    VdbWriter(const VdbWriter&) = delete;
    VdbWriter& operator=(const VdbWriter&) = delete;

    /// Inserts `slab` (width x height x n slices with grid `grid`'s channel count) as z
    /// slices [z0, z0 + n). Slabs must not overlap; any order. Throws std::invalid_argument
    /// for a slab that does not fit.
    void add_slab(size_t grid, const Volume& slab, int z0);
    /// Prunes the grids and writes them all into `file` (a transaction's temporary file: see
    /// WriteTransaction::write_with), every write checked. False, with error naming
    /// `display_path` and the reason ("no space left on device"), on failure.
    bool write(OutputFile& file, const std::string& display_path, std::string& error);
    /// The same to `path`, atomically (a transaction of one file).
    bool write(const std::string& path, const std::string& display_path, std::string& error);
    /// Per grid, after the slabs are in (pruned when write() has run).
    std::vector<VdbGridStats> stats() const;

    /// The grids being built: defined beside OpenVDB (vdb.cpp), opaque everywhere else.
    struct Impl;

private:
    Impl* m_impl;  // owned; vdb_backend().destroy_writer frees it
};

/// Reads one grid (`grid`; when empty, 'density' if there is one, else the first by name)
/// of a .vdb file into a dense volume over its bake domain (the texgraph:size metadata when
/// present, else the active bounding box). See read_volume_file for errors.
std::optional<SampledVolume> read_vdb(const std::string& path, const std::string& grid, size_t max_bytes,
                                      std::string& error);

}  // namespace texgraph
