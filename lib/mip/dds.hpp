#pragma once
// DDS files (DirectDraw Surface), the texture container game engines import: a mip
// pyramid, 2D or 3D (a volume texture), uncompressed.
//
// The file has the 124-byte DDS header (with the legacy pixel format where one exists:
// 32-bit RGBA masks, D3DFMT_A16B16G16R16F, D3DFMT_L16), plus for sRGB data the DX10
// extension header that names DXGI_FORMAT_R8G8B8A8_UNORM_SRGB; then every level, level 0
// first; a volume level holds its slices one after the other. Rows are tightly packed.
//
// Channels map as engines expect: one channel becomes grey (r = g = b) with opaque alpha
// for the RGBA formats; three channels get opaque alpha; `r16` stores channel 0 only.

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
};
const char* dds_format_name(DdsFormat f);  // "rgba8", "rgba8_srgb", "rgba16f", "r16"
std::optional<DdsFormat> parse_dds_format(const std::string& s);
/// The DXGI_FORMAT value of the data (the DX10 header records it for rgba8_srgb).
uint32_t dds_dxgi_format(DdsFormat f);

/// The whole file's bytes for `pyramid` (all its levels) in `format`.
std::vector<uint8_t> encode_dds(const MipPyramid& pyramid, DdsFormat format);

}  // namespace texgraph
