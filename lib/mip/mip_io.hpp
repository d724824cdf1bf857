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

#include <cstdint>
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

/// How write_streamed_mip_pyramid() makes a pyramid whose base is too large to hold.
struct StreamedMipOptions {
    /// Filter, wrap mode and normal-map renormalisation, as fill_mip_levels() takes them;
    /// alpha_channel must be -1 (colour filtered as given, as bakes filter packed maps).
    MipOptions mip;
    /// Level 0's rows are sRGB-encoded colour as an 8- or 16-bit file stores it (in [0, 1]):
    /// decoded for filtering, the coarser levels encoded again (alpha, the last of 2 or 4
    /// channels, never), as `texgraph mip` does with such a file.
    bool srgb = false;
    /// Rows asked of `base` at a time, and of each coarser level (a multiple of the tile).
    int band = 64;
};

/// The memory write_streamed_mip_pyramid() holds for the pyramid beyond the writer's own
/// buffers: the reducers' rows of every level streamed (MipRowReducer::bytes()), a band of
/// level 0 decoded to linear light (sRGB data), and the small levels made in memory (at most
/// a band of level 0 as floats).
size_t streamed_mip_bytes(int width, int height, int channels, const StreamedMipOptions& options);
/// The bytes of the temporary files it writes beside `path` while it runs (the levels too
/// large to hold, as floats: about a third of level 0 as floats), removed as it goes.
uint64_t streamed_mip_disk_bytes(int width, int height, int channels, const StreamedMipOptions& options);

/// Writes the tiled, mipmapped EXR or TIFF of a width x height image whose level 0 comes from
/// `base` band by band, with every level's texels those fill_mip_levels() gives the whole
/// image (bit for bit): level 0 is written as `base` gives it (options.file.srgb is not
/// applied: the values are as stored); each coarser level is made from the one above while
/// that one is written (MipRowReducer), kept in a temporary file beside `path` until its turn
/// when it is large, and the levels below a band's size in memory. The metadata is that of
/// write_mip_pyramid(). False with error set on failure; the temporary files are removed.
bool write_streamed_mip_pyramid(WriteTransaction& files, const std::string& path, int width, int height,
                                int channels, const MipWriteOptions& options,
                                const StreamedMipOptions& stream, const RowSource& base, std::string& error);

}  // namespace texgraph
