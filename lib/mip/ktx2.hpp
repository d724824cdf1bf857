#pragma once
// KTX 2.0 files (Khronos' GPU texture container, the one glTF's KHR_texture_basisu and
// Vulkan loaders read): a 2D mip pyramid in any DdsFormat, the same payload bytes as the DDS
// writer's (BC1-BC5, BC7 blocks or uncompressed texels), under KTX2's header.
//
// The file holds: the 80-byte header (vkFormat, typeSize, pixel sizes with pixelDepth 0,
// layerCount 0, faceCount 1, levelCount, supercompressionScheme 0 = none) and its index; the
// level index (level 0 first: each level's byte offset, byte length and uncompressed byte
// length, equal without supercompression); a Data Format Descriptor (one basic descriptor
// block, version 2: colour model RGBSDA for uncompressed data, BC1A/BC3/BC4/BC5/BC7 for the
// blocks, BT.709 primaries, linear or sRGB transfer, straight alpha, one sample per channel
// or per block half); key/value data (`KTXorientation` = `rd`: rows run down, as texgraph's
// images do; `KTXwriter` = `texgraph`); then the levels, smallest first as KTX2 orders them,
// each aligned to lcm(texel block bytes, 4).
//
// Not written: Basis Universal or Zstandard supercompression, BasisLZ/UASTC payloads, cube
// maps, arrays and 3D textures (write volumes as DDS).

#include <cstdint>
#include <vector>

#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {

/// The VkFormat value of a format (VK_FORMAT_R8G8B8A8_UNORM = 37, ..., BC7_SRGB_BLOCK = 146).
uint32_t ktx2_vk_format(DdsFormat f);

/// The whole KTX2 file for a 2D `pyramid` (all its levels) in `format`.
std::vector<uint8_t> encode_ktx2(const MipPyramid& pyramid, DdsFormat format);

}  // namespace texgraph
