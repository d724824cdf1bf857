#pragma once
// The mip pyramid of an image file, written as `texgraph mip` writes it: the image read, its
// pyramid filtered (mip_pyramid.hpp) and written as one tiled mipmapped EXR or TIFF, a DDS with
// its chain, or one file per level (mip_io.hpp).
//
// Common principles: those of bake jobs (bake_job.hpp). Every setting, the input and the memory
// the pyramid needs are checked before anything is read into it; the files are written under
// temporary names and renamed into place when all were written.

#include <string>

#include "bake/bake_job.hpp"

namespace texgraph {

/// Everything `texgraph mip` takes, text as given (flag spelling).
struct MipSettings {
    std::string input;
    std::string output;
    std::string filter = "box";
    std::string wrap;                 // "": repeat (clamp for a cube map's faces)
    std::string colorspace = "auto";  // auto (the file's), srgb or linear
    std::string bit_depth;            // "": the input's
    std::string dds_format;           // "": from the data
    bool normal_map = false;
    bool level_files = false;
    bool cube = false;  // `input` names six faces with {face}: a DDS cube map
    int tile_size = 64;
    std::string compression = "zip";
    std::string max_memory;  // "": the default
    int threads = 0;
};

/// Makes the pyramid's files. The summary has one line, "wrote PATH (WxH, N levels, FILTER,
/// WRAP)". With `cube`, the six faces' pyramids in one DDS cube map (dds.hpp, encode_dds_cube).
JobResult mip_job(const MipSettings& settings, JobLog& log);

}  // namespace texgraph
