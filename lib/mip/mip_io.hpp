#pragma once
// Writing a mip pyramid: where its levels go, by the destination's extension.
//
// - `.exr`, `.tif`, `.tiff`: one tiled, mipmapped file with the metadata OpenImageIO's
//   texture system reads (`textureformat`, `wrapmodes`), as `maketx` writes them.
// - `.dds`: one DDS file with the full chain (2D or a volume texture).
// - `.ktx2`: one KTX 2.0 file with the full chain (2D), the DDS formats' payloads (ktx2.hpp).
// - any other image format (`.png`, `.jpg`, `.tga`, `.hdr`), or `level_files`: one file per
//   level, `name.mip0.png`, `name.mip1.png`, ... (level_file_name).
// Every file is written through a WriteTransaction: nothing appears until all are written.

#include <optional>
#include <string>
#include <vector>

#include "image/image_io.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {

enum class MipContainer { Mipmapped, Dds, Ktx2, LevelFiles };

struct MipWriteOptions {
    WriteOptions file;                 // depth, sRGB encoding and metadata of image files
    WrapMode wrap = WrapMode::Repeat;  // recorded in mipmapped files
    std::optional<DdsFormat> dds;      // DDS and KTX2 only; default_dds_format() when empty
    bool level_files = false;          // one file per level even for EXR and TIFF
};

/// Whether `path` names a DDS file (by its extension).
bool is_dds_path(const std::string& path);
/// Whether `path` names a KTX2 file (.ktx2).
bool is_ktx2_path(const std::string& path);
/// Whether `path` names a GPU texture container, DDS or KTX2: a file whose format is a
/// DdsFormat (--dds-format).
bool is_gpu_texture_path(const std::string& path);
MipContainer mip_container(const std::string& path, bool level_files);
/// `dir/name.ext` -> `dir/name.mip<level>.ext`.
std::string level_file_name(const std::string& path, int level);
/// The DDS format for data of `channels` channels: r16 for one linear channel, rgba8_srgb for
/// sRGB colour, rgba16f for half or float data, rgba8 otherwise.
DdsFormat default_dds_format(int channels, bool srgb, BitDepth depth);

/// Writes the pyramid to `path` (3D pyramids only as DDS) and appends the names of the
/// files it wrote to `written`. False with `error` set on failure.
bool write_mip_pyramid(WriteTransaction& files, const MipPyramid& pyramid, const std::string& path,
                       const MipWriteOptions& options, std::vector<std::string>& written, std::string& error);

}  // namespace texgraph
