#include "mip/ktx2.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <numeric>
#include <string>

namespace texgraph {

uint32_t ktx2_vk_format(DdsFormat f) {
    switch (f) {
        case DdsFormat::Rgba8:
            return 37;  // VK_FORMAT_R8G8B8A8_UNORM
        case DdsFormat::Rgba8Srgb:
            return 43;  // VK_FORMAT_R8G8B8A8_SRGB
        case DdsFormat::Rgba16f:
            return 97;  // VK_FORMAT_R16G16B16A16_SFLOAT
        case DdsFormat::R16:
            return 70;  // VK_FORMAT_R16_UNORM
        case DdsFormat::Bc1:
            return 133;  // VK_FORMAT_BC1_RGBA_UNORM_BLOCK (Direct3D's BC1: 1-bit alpha)
        case DdsFormat::Bc1Srgb:
            return 134;
        case DdsFormat::Bc3:
            return 137;
        case DdsFormat::Bc3Srgb:
            return 138;
        case DdsFormat::Bc4:
            return 139;  // VK_FORMAT_BC4_UNORM_BLOCK
        case DdsFormat::Bc5:
            return 141;  // VK_FORMAT_BC5_UNORM_BLOCK
        case DdsFormat::Bc7:
            return 145;
        case DdsFormat::Bc7Srgb:
            return 146;
    }
    return 0;
}

namespace {

void put32(std::vector<uint8_t>& b, uint32_t v) {
    for (int k = 0; k < 4; ++k) b.push_back(static_cast<uint8_t>(v >> (8 * k)));
}
void set32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) b[at + k] = static_cast<uint8_t>(v >> (8 * k));
}
void set64(std::vector<uint8_t>& b, size_t at, uint64_t v) {
    for (int k = 0; k < 8; ++k) b[at + k] = static_cast<uint8_t>(v >> (8 * k));
}

// Khronos Data Format values (colour models, channels, sample qualifiers).
constexpr uint32_t kModelRgbsda = 1, kModelBc1a = 128, kModelBc3 = 130, kModelBc4 = 131, kModelBc5 = 132,
                   kModelBc7 = 134;
constexpr uint32_t kPrimariesBt709 = 1, kTransferLinear = 1, kTransferSrgb = 2;
constexpr uint32_t kChannelAlpha = 15, kChannelBc1aAlphaPresent = 1;
constexpr uint32_t kQualifierLinear = 0x10, kQualifierSigned = 0x40, kQualifierFloat = 0x80;

struct Sample {
    uint32_t bit_offset, bit_length, channel, qualifiers, lower, upper;
};

/// The Data Format Descriptor (dfdTotalSize and one basic descriptor block).
std::vector<uint8_t> data_format_descriptor(DdsFormat f) {
    const bool srgb = dds_srgb(f);
    uint32_t model = kModelRgbsda;
    uint32_t block = 0;  // texelBlockDimension0..3, each one less than the dimension
    uint32_t bytes = 0;
    std::vector<Sample> samples;
    const uint32_t whole = 0xffffffffu;
    switch (f) {
        case DdsFormat::Rgba8:
        case DdsFormat::Rgba8Srgb:
            bytes = 4;
            for (uint32_t c = 0; c < 4; ++c)
                samples.push_back(
                    {8 * c, 7, c == 3 ? kChannelAlpha : c, c == 3 && srgb ? kQualifierLinear : 0, 0, 255});
            break;
        case DdsFormat::Rgba16f:
            bytes = 8;
            for (uint32_t c = 0; c < 4; ++c)
                samples.push_back({16 * c, 15, c == 3 ? kChannelAlpha : c, kQualifierFloat | kQualifierSigned,
                                   0xbf800000u, 0x3f800000u});  // -1.0f, 1.0f
            break;
        case DdsFormat::R16:
            bytes = 2;
            samples.push_back({0, 15, 0, 0, 0, 65535});
            break;
        case DdsFormat::Bc1:
        case DdsFormat::Bc1Srgb:
            // BC1A_ALPHAPRESENT: Direct3D's BC1 (VK_FORMAT_BC1_RGBA_*) may hold 1-bit alpha.
            model = kModelBc1a;
            samples.push_back({0, 63, kChannelBc1aAlphaPresent, 0, 0, whole});
            break;
        case DdsFormat::Bc3:
        case DdsFormat::Bc3Srgb:
            model = kModelBc3;
            samples.push_back({0, 63, kChannelAlpha, 0, 0, whole});
            samples.push_back({64, 63, 0, 0, 0, whole});
            break;
        case DdsFormat::Bc4:
            model = kModelBc4;
            samples.push_back({0, 63, 0, 0, 0, whole});
            break;
        case DdsFormat::Bc5:
            model = kModelBc5;
            samples.push_back({0, 63, 0, 0, 0, whole});
            samples.push_back({64, 63, 1, 0, 0, whole});
            break;
        case DdsFormat::Bc7:
        case DdsFormat::Bc7Srgb:
            model = kModelBc7;
            samples.push_back({0, 127, 0, 0, 0, whole});
            break;
    }
    if (dds_block_compressed(f)) {
        block = 3 | 3 << 8;  // 4 x 4 x 1 x 1
        bytes = static_cast<uint32_t>(dds_block_bytes(f));
    }
    std::vector<uint8_t> d;
    const uint32_t block_size = 24 + 16 * static_cast<uint32_t>(samples.size());
    put32(d, 4 + block_size);        // dfdTotalSize
    put32(d, 0);                     // vendorId 0 (Khronos), descriptorType 0 (basic)
    put32(d, 2 | block_size << 16);  // versionNumber 2 (KDF 1.3), descriptorBlockSize
    put32(d, model | kPrimariesBt709 << 8 |
                 (srgb ? kTransferSrgb : kTransferLinear) << 16);  // flags 0: straight alpha
    put32(d, block);
    put32(d, bytes);  // bytesPlane0, 1-3 zero
    put32(d, 0);      // bytesPlane4-7
    for (const Sample& s : samples) {
        put32(d, s.bit_offset | s.bit_length << 16 | (s.channel | s.qualifiers) << 24);
        put32(d, 0);  // sample position 0, 0, 0, 0
        put32(d, s.lower);
        put32(d, s.upper);
    }
    return d;
}

/// One key/value entry: its length, key, NUL, value, NUL, padding to 4 bytes.
void key_value(std::vector<uint8_t>& b, const std::string& key, const std::string& value) {
    put32(b, static_cast<uint32_t>(key.size() + 1 + value.size() + 1));
    b.insert(b.end(), key.begin(), key.end());
    b.push_back(0);
    b.insert(b.end(), value.begin(), value.end());
    b.push_back(0);
    while (b.size() % 4) b.push_back(0);
}

}  // namespace

std::vector<uint8_t> encode_ktx2(const MipPyramid& pyramid, DdsFormat format) {
    const int levels = pyramid.levels();
    const MipLevel& base = pyramid.level(0);
    static const uint8_t kIdentifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                            0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    std::vector<uint8_t> b(std::begin(kIdentifier), std::end(kIdentifier));
    put32(b, ktx2_vk_format(format));
    // typeSize: the size of the data type (2 for 16-bit components), 1 for blocks and bytes.
    put32(b, format == DdsFormat::Rgba16f || format == DdsFormat::R16 ? 2 : 1);
    put32(b, static_cast<uint32_t>(base.width));
    put32(b, static_cast<uint32_t>(base.height));
    put32(b, 0);  // pixelDepth: 2D
    put32(b, 0);  // layerCount: not an array
    put32(b, 1);  // faceCount
    put32(b, static_cast<uint32_t>(levels));
    put32(b, 0);  // supercompressionScheme: none
    const size_t index_at = b.size();
    b.resize(b.size() + 4 * 4 + 2 * 8);  // dfd, kvd, sgd offsets and lengths
    const size_t levels_at = b.size();
    b.resize(b.size() + static_cast<size_t>(levels) * 3 * 8);  // level index

    const std::vector<uint8_t> dfd = data_format_descriptor(format);
    set32(b, index_at, static_cast<uint32_t>(b.size()));
    set32(b, index_at + 4, static_cast<uint32_t>(dfd.size()));
    b.insert(b.end(), dfd.begin(), dfd.end());
    const size_t kvd_at = b.size();
    key_value(b, "KTXorientation", "rd");
    key_value(b, "KTXwriter", "texgraph");
    set32(b, index_at + 8, static_cast<uint32_t>(kvd_at));
    set32(b, index_at + 12, static_cast<uint32_t>(b.size() - kvd_at));
    // No supercompression global data: sgdByteOffset and sgdByteLength stay 0.

    // Levels, smallest first, each aligned to lcm(texel block bytes, 4).
    const int unit = dds_block_compressed(format)   ? dds_block_bytes(format)
                     : format == DdsFormat::Rgba16f ? 8
                     : format == DdsFormat::R16     ? 2
                                                    : 4;
    const size_t align = std::lcm(static_cast<size_t>(unit), size_t{4});
    for (int k = levels - 1; k >= 0; --k) {
        const MipLevel& l = pyramid.level(k);
        while (b.size() % align) b.push_back(0);
        const size_t at = b.size();
        const size_t length = dds_slice_bytes(format, l.width, l.height);
        b.resize(at + length);
        encode_dds_slice(pyramid.data(k), l.width, l.height, pyramid.channels(), format, b.data() + at);
        const size_t entry = levels_at + static_cast<size_t>(k) * 24;
        set64(b, entry, at);
        set64(b, entry + 8, length);
        set64(b, entry + 16, length);
    }
    return b;
}

}  // namespace texgraph
