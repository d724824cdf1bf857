#pragma once
// DDS files (DirectDraw Surface), the texture container game engines import: a mip
// pyramid, 2D, 3D (a volume texture) or a cube map (six faces), uncompressed or block-compressed (BC1-BC5,
// BC7).
//
// The file has the 124-byte DDS header (with the legacy pixel format where one exists:
// 32-bit RGBA masks, D3DFMT_A16B16G16R16F, D3DFMT_L16, the FourCCs DXT1, DXT5, ATI1 and
// ATI2), plus for sRGB data the DX10 extension header that names the DXGI_FORMAT_*_SRGB
// format; then every level, level 0 first; a volume level holds its slices one after the
// other. Rows are tightly packed; block-compressed levels are rows of 4x4 blocks, each slice
// compressed on its own, levels smaller than a block padded (as Direct3D requires).
//
// Channels map as engines expect: one channel becomes grey (r = g = b) with opaque alpha
// for the RGBA formats; three channels get opaque alpha; `r16` and `bc4` store channel 0
// only, `bc5` channels 0 and 1 (a normal map's x and y).
//
// Block compression: BC1-BC5 are libsquish's (Debian's libsquish 1.15) with its cluster fit,
// BC7 texgraph's own encoder (mip/bc7.hpp; BC7 always has the DX10 header, it has no legacy
// FourCC); over the levels' 4-row strips in parallel; the bytes do not depend on the thread
// count.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mip/mip_pyramid.hpp"

namespace texgraph {

enum class DdsFormat {
    Rgba8,      // DXGI_FORMAT_R8G8B8A8_UNORM: linear data (masks, normals)
    Rgba8Srgb,  // DXGI_FORMAT_R8G8B8A8_UNORM_SRGB: colour, sRGB-encoded
    Rgba16f,    // DXGI_FORMAT_R16G16B16A16_FLOAT: HDR colour
    R16,        // DXGI_FORMAT_R16_UNORM: heights
    Bc1,        // DXGI_FORMAT_BC1_UNORM: RGB (1-bit alpha), 4 bits a texel
    Bc1Srgb,    // DXGI_FORMAT_BC1_UNORM_SRGB
    Bc3,        // DXGI_FORMAT_BC3_UNORM: RGBA, 8 bits a texel
    Bc3Srgb,    // DXGI_FORMAT_BC3_UNORM_SRGB
    Bc4,        // DXGI_FORMAT_BC4_UNORM: one channel (masks, heights at 8 bits), 4 bits a texel
    Bc5,        // DXGI_FORMAT_BC5_UNORM: two channels (normal maps' x and y), 8 bits a texel
    Bc7,        // DXGI_FORMAT_BC7_UNORM: RGBA, 8 bits a texel, higher quality than BC1/BC3
    Bc7Srgb,    // DXGI_FORMAT_BC7_UNORM_SRGB
};
/// "rgba8", "rgba8_srgb", "rgba16f", "r16", "bc1", "bc1_srgb", "bc3", "bc3_srgb", "bc4", "bc5",
/// "bc7", "bc7_srgb".
const char* dds_format_name(DdsFormat f);
/// Every format, in that order.
const std::vector<DdsFormat>& all_dds_formats();
/// Whether the format stores 4x4 blocks (BC1-BC5, BC7).
bool dds_block_compressed(DdsFormat f);
/// Whether the format holds sRGB-encoded colour (rgba8_srgb, bc1_srgb, bc3_srgb, bc7_srgb).
bool dds_srgb(DdsFormat f);
/// Whether the format holds one channel (r16, bc4).
bool dds_single_channel(DdsFormat f);
std::optional<DdsFormat> parse_dds_format(const std::string& s);
/// The DXGI_FORMAT value of the data (the DX10 header records it for the sRGB formats and BC7).
uint32_t dds_dxgi_format(DdsFormat f);
/// The bytes of one 4x4 block (8 or 16), 0 for uncompressed formats.
int dds_block_bytes(DdsFormat f);
/// The bytes of one w x h slice in format f (rows of blocks for the block-compressed formats).
size_t dds_slice_bytes(DdsFormat f, int width, int height);
/// One slice (w x h texels of `channels` floats, linear) in format f, as the DDS file stores it
/// (the payload of KTX2 files too); `out` holds dds_slice_bytes(f, w, h). Parallel over rows.
void encode_dds_slice(const float* texels, int width, int height, int channels, DdsFormat f, uint8_t* out);

/// The whole file's bytes for `pyramid` (all its levels) in `format`.
std::vector<uint8_t> encode_dds(const MipPyramid& pyramid, DdsFormat format);
/// A cube map's file: six square pyramids of one shape, the faces +X, -X, +Y, -Y, +Z, -Z (as
/// Direct3D orders them; `texgraph preview --env-cube`'s px nx py ny pz nz), each face's levels
/// after the previous face's, every level compressed on its own; DDSCAPS2_CUBEMAP with all six
/// faces, and in the DX10 header (sRGB, BC7) the TEXTURECUBE flag. Throws std::invalid_argument
/// for faces that are not six such pyramids.
std::vector<uint8_t> encode_dds_cube(const std::vector<MipPyramid>& faces, DdsFormat format);

}  // namespace texgraph
