#include "mip/dds.hpp"

#include <Imath/half.h>

#include <squish.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "image/color_space.hpp"
#include "mip/bc7.hpp"
#include "parallel/parallel.hpp"

namespace texgraph {

const char* dds_format_name(DdsFormat f) {
    switch (f) {
        case DdsFormat::Rgba8:
            return "rgba8";
        case DdsFormat::Rgba8Srgb:
            return "rgba8_srgb";
        case DdsFormat::Rgba16f:
            return "rgba16f";
        case DdsFormat::R16:
            return "r16";
        case DdsFormat::Bc1:
            return "bc1";
        case DdsFormat::Bc1Srgb:
            return "bc1_srgb";
        case DdsFormat::Bc3:
            return "bc3";
        case DdsFormat::Bc3Srgb:
            return "bc3_srgb";
        case DdsFormat::Bc4:
            return "bc4";
        case DdsFormat::Bc5:
            return "bc5";
        case DdsFormat::Bc7:
            return "bc7";
        case DdsFormat::Bc7Srgb:
            return "bc7_srgb";
    }
    return "?";
}

const std::vector<DdsFormat>& all_dds_formats() {
    static const std::vector<DdsFormat> kAll = {DdsFormat::Rgba8, DdsFormat::Rgba8Srgb, DdsFormat::Rgba16f,
                                                DdsFormat::R16,   DdsFormat::Bc1,       DdsFormat::Bc1Srgb,
                                                DdsFormat::Bc3,   DdsFormat::Bc3Srgb,   DdsFormat::Bc4,
                                                DdsFormat::Bc5,   DdsFormat::Bc7,       DdsFormat::Bc7Srgb};
    return kAll;
}

bool dds_block_compressed(DdsFormat f) {
    return f != DdsFormat::Rgba8 && f != DdsFormat::Rgba8Srgb && f != DdsFormat::Rgba16f &&
           f != DdsFormat::R16;
}

bool dds_srgb(DdsFormat f) {
    return f == DdsFormat::Rgba8Srgb || f == DdsFormat::Bc1Srgb || f == DdsFormat::Bc3Srgb ||
           f == DdsFormat::Bc7Srgb;
}

bool dds_single_channel(DdsFormat f) { return f == DdsFormat::R16 || f == DdsFormat::Bc4; }

std::optional<DdsFormat> parse_dds_format(const std::string& s) {
    for (DdsFormat f : all_dds_formats())
        if (s == dds_format_name(f)) return f;
    return std::nullopt;
}

uint32_t dds_dxgi_format(DdsFormat f) {
    switch (f) {
        case DdsFormat::Rgba8:
            return 28;  // DXGI_FORMAT_R8G8B8A8_UNORM
        case DdsFormat::Rgba8Srgb:
            return 29;  // DXGI_FORMAT_R8G8B8A8_UNORM_SRGB
        case DdsFormat::Rgba16f:
            return 10;  // DXGI_FORMAT_R16G16B16A16_FLOAT
        case DdsFormat::R16:
            return 56;  // DXGI_FORMAT_R16_UNORM
        case DdsFormat::Bc1:
            return 71;
        case DdsFormat::Bc1Srgb:
            return 72;
        case DdsFormat::Bc3:
            return 77;
        case DdsFormat::Bc3Srgb:
            return 78;
        case DdsFormat::Bc4:
            return 80;
        case DdsFormat::Bc5:
            return 83;
        case DdsFormat::Bc7:
            return 98;
        case DdsFormat::Bc7Srgb:
            return 99;
    }
    return 0;
}

int dds_block_bytes(DdsFormat f) {
    switch (f) {
        case DdsFormat::Bc1:
        case DdsFormat::Bc1Srgb:
        case DdsFormat::Bc4:
            return 8;
        case DdsFormat::Bc3:
        case DdsFormat::Bc3Srgb:
        case DdsFormat::Bc5:
        case DdsFormat::Bc7:
        case DdsFormat::Bc7Srgb:
            return 16;
        default:
            return 0;
    }
}

namespace {

// Header flags, from Microsoft's DDS reference.
constexpr uint32_t kCaps = 0x1, kHeight = 0x2, kWidth = 0x4, kPitch = 0x8, kPixelFormat = 0x1000,
                   kMipMapCount = 0x20000, kLinearSize = 0x80000, kDepth = 0x800000;
constexpr uint32_t kCapsComplex = 0x8, kCapsTexture = 0x1000, kCapsMipmap = 0x400000;
constexpr uint32_t kCaps2Volume = 0x200000;
// DDSCAPS2_CUBEMAP with the six DDSCAPS2_CUBEMAP_POSITIVEX ... NEGATIVEZ face bits.
constexpr uint32_t kCaps2CubeAllFaces = 0x200 | 0x400 | 0x800 | 0x1000 | 0x2000 | 0x4000 | 0x8000;
constexpr uint32_t kMiscTextureCube = 0x4;  // D3D11_RESOURCE_MISC_TEXTURECUBE
constexpr uint32_t kPixelAlpha = 0x1, kPixelFourCC = 0x4, kPixelRgb = 0x40, kPixelLuminance = 0x20000;
constexpr uint32_t kDimension2D = 3, kDimension3D = 4;

/// Little-endian writes into a buffer sized in advance.
struct Writer {
    uint8_t* p;
    void u8(uint8_t v) { *p++ = v; }
    void u16(uint16_t v) {
        u8(static_cast<uint8_t>(v));
        u8(static_cast<uint8_t>(v >> 8));
    }
    void u32(uint32_t v) {
        for (int k = 0; k < 4; ++k) u8(static_cast<uint8_t>(v >> (8 * k)));
    }
    void tag(const char (&t)[5]) {
        for (int k = 0; k < 4; ++k) u8(static_cast<uint8_t>(t[k]));
    }
};

int texel_bytes(DdsFormat f) {
    switch (f) {
        case DdsFormat::Rgba8:
        case DdsFormat::Rgba8Srgb:
            return 4;
        case DdsFormat::Rgba16f:
            return 8;
        case DdsFormat::R16:
            return 2;
        default:
            return 0;  // block-compressed
    }
}

/// libsquish's flags for a block-compressed format.
int squish_flags(DdsFormat f) {
    switch (f) {
        case DdsFormat::Bc1:
        case DdsFormat::Bc1Srgb:
            return squish::kDxt1 | squish::kColourClusterFit;
        case DdsFormat::Bc3:
        case DdsFormat::Bc3Srgb:
            return squish::kDxt5 | squish::kColourClusterFit;
        case DdsFormat::Bc4:
            return squish::kBc4;
        case DdsFormat::Bc5:
            return squish::kBc5;
        default:
            return 0;
    }
}

/// The texel's RGBA, with grey and opaque alpha filled in for fewer channels.
void rgba(const float* p, int nc, float out[4]) {
    if (nc == 1) {
        out[0] = out[1] = out[2] = p[0];
        out[3] = 1.0f;
    } else if (nc == 2) {
        out[0] = out[1] = out[2] = p[0];
        out[3] = p[1];
    } else {
        out[0] = p[0];
        out[1] = p[1];
        out[2] = p[2];
        out[3] = nc >= 4 ? p[3] : 1.0f;
    }
}

uint8_t unorm8(float v) {
    if (!(v == v)) v = 0.0f;
    return static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}
uint16_t unorm16(float v) {
    if (!(v == v)) v = 0.0f;
    return static_cast<uint16_t>(std::clamp(v, 0.0f, 1.0f) * 65535.0f + 0.5f);
}

}  // namespace

size_t dds_slice_bytes(DdsFormat f, int width, int height) {
    if (dds_block_compressed(f))
        return static_cast<size_t>((width + 3) / 4) * static_cast<size_t>((height + 3) / 4) *
               dds_block_bytes(f);
    return static_cast<size_t>(width) * static_cast<size_t>(height) * texel_bytes(f);
}

void encode_dds_slice(const float* src, int width, int height, int nc, DdsFormat format, uint8_t* out) {
    const size_t texels = static_cast<size_t>(width) * height;
    if (!dds_block_compressed(format)) {
        Writer b{out};
        const float* p = src;
        for (size_t i = 0; i < texels; ++i, p += nc) {
            float c[4];
            rgba(p, nc, c);
            switch (format) {
                case DdsFormat::Rgba8:
                    for (float v : c) b.u8(unorm8(v));
                    break;
                case DdsFormat::Rgba8Srgb:
                    for (int j = 0; j < 3; ++j) b.u8(unorm8(srgb_encode(c[j])));
                    b.u8(unorm8(c[3]));
                    break;
                case DdsFormat::Rgba16f:
                    for (float v : c) b.u16(Imath::half(v).bits());
                    break;
                case DdsFormat::R16:
                    b.u16(unorm16(p[0]));
                    break;
                default:
                    break;
            }
        }
        return;
    }
    // The slice to RGBA8 (sRGB-encoded colour for the _srgb formats), then its 4-row strips
    // compressed in parallel, each into its own place.
    std::vector<uint8_t> rgba8(texels * 4);
    const bool srgb = dds_srgb(format);
    parallel::parallel_for_ranges(size_t{0}, texels, 4096, [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) {
            float c[4];
            rgba(src + i * nc, nc, c);
            if (format == DdsFormat::Bc4 || format == DdsFormat::Bc5) {
                // Channel 0 (and 1) as they are: a grey image's one channel, a normal map's
                // x and y.
                c[0] = src[i * nc];
                c[1] = nc > 1 ? src[i * nc + 1] : c[0];
            }
            for (int j = 0; j < 4; ++j) rgba8[i * 4 + j] = unorm8(srgb && j < 3 ? srgb_encode(c[j]) : c[j]);
        }
    });
    const size_t strip_bytes = static_cast<size_t>(width + 3) / 4 * dds_block_bytes(format);
    const int strips = (height + 3) / 4;
    const bool bc7 = format == DdsFormat::Bc7 || format == DdsFormat::Bc7Srgb;
    const int flags = squish_flags(format);
    parallel::parallel_for(0, strips, [&](int s) {
        const int rows = std::min(4, height - 4 * s);
        const uint8_t* strip = rgba8.data() + static_cast<size_t>(4 * s) * width * 4;
        uint8_t* dst = out + static_cast<size_t>(s) * strip_bytes;
        if (bc7)
            encode_bc7_strip(strip, width, rows, dst);
        else
            squish::CompressImage(strip, width, rows, dst, flags);
    });
}

namespace {

// A texture (one pyramid) or a cube map (six, +X -X +Y -Y +Z -Z): each surface's levels, level
// 0 first, one surface after the other, as Direct3D lays out a cube map's faces.
std::vector<uint8_t> encode_surfaces(const std::vector<const MipPyramid*>& surfaces, DdsFormat format) {
    const MipPyramid& pyramid = *surfaces[0];
    const bool cube = surfaces.size() == 6;
    const MipLevel& base = pyramid.level(0);
    const bool volume = pyramid.is_3d();
    const bool mips = pyramid.levels() > 1;
    const int bpp = texel_bytes(format);
    const bool blocks = dds_block_compressed(format);
    // The bytes of one slice of level k.
    auto slice_bytes = [&](int k) {
        const MipLevel& l = pyramid.level(k);
        return dds_slice_bytes(format, l.width, l.height);
    };
    size_t payload = 0;
    for (int k = 0; k < pyramid.levels(); ++k) payload += slice_bytes(k) * pyramid.level(k).depth;
    payload *= surfaces.size();
    const bool dx10 = dds_srgb(format) || format == DdsFormat::Bc7;
    std::vector<uint8_t> bytes(4 + 124 + (dx10 ? 20 : 0) + payload);
    Writer b{bytes.data()};
    b.tag("DDS ");
    b.u32(124);
    b.u32(kCaps | kHeight | kWidth | (blocks ? kLinearSize : kPitch) | kPixelFormat |
          (mips ? kMipMapCount : 0) | (volume ? kDepth : 0));
    b.u32(static_cast<uint32_t>(base.height));
    b.u32(static_cast<uint32_t>(base.width));
    // The pitch of a row of level 0, or a compressed level 0's size.
    b.u32(
        static_cast<uint32_t>(blocks ? slice_bytes(0) * base.depth : static_cast<size_t>(base.width) * bpp));
    b.u32(volume ? static_cast<uint32_t>(base.depth) : 0);
    b.u32(static_cast<uint32_t>(pyramid.levels()));
    for (int k = 0; k < 11; ++k) b.u32(0);
    // Pixel format. The legacy description is used where one exists, since older readers
    // (OpenImageIO 2.4 among them) know only those; sRGB needs the DX10 extension header.
    b.u32(32);
    switch (format) {
        case DdsFormat::Rgba8:  // DDPF_RGB | DDPF_ALPHAPIXELS, bytes R, G, B, A
            b.u32(kPixelRgb | kPixelAlpha);
            b.u32(0);
            b.u32(32);
            b.u32(0x000000ff);
            b.u32(0x0000ff00);
            b.u32(0x00ff0000);
            b.u32(0xff000000);
            break;
        case DdsFormat::Rgba16f:  // D3DFMT_A16B16G16R16F
            b.u32(kPixelFourCC);
            b.u32(113);
            for (int k = 0; k < 5; ++k) b.u32(0);
            break;
        case DdsFormat::R16:  // D3DFMT_L16: one 16-bit channel
            b.u32(kPixelLuminance);
            b.u32(0);
            b.u32(16);
            b.u32(0xffff);
            for (int k = 0; k < 3; ++k) b.u32(0);
            break;
        case DdsFormat::Bc1:
        case DdsFormat::Bc3:
        case DdsFormat::Bc4:
        case DdsFormat::Bc5:
            b.u32(kPixelFourCC);
            b.tag(format == DdsFormat::Bc1   ? "DXT1"
                  : format == DdsFormat::Bc3 ? "DXT5"
                  : format == DdsFormat::Bc4 ? "ATI1"
                                             : "ATI2");
            for (int k = 0; k < 5; ++k) b.u32(0);
            break;
        case DdsFormat::Rgba8Srgb:
        case DdsFormat::Bc1Srgb:
        case DdsFormat::Bc3Srgb:
        case DdsFormat::Bc7:
        case DdsFormat::Bc7Srgb:
            b.u32(kPixelFourCC);
            b.tag("DX10");
            for (int k = 0; k < 5; ++k) b.u32(0);
            break;
    }
    b.u32(kCapsTexture | (mips || volume || cube ? kCapsComplex : 0) | (mips ? kCapsMipmap : 0));
    b.u32(volume ? kCaps2Volume : cube ? kCaps2CubeAllFaces : 0);
    for (int k = 0; k < 3; ++k) b.u32(0);
    if (dx10) {
        // DX10 extension: format, dimension, misc flags, array size, alpha mode (straight).
        b.u32(dds_dxgi_format(format));
        b.u32(volume ? kDimension3D : kDimension2D);
        b.u32(cube ? kMiscTextureCube : 0);
        b.u32(1);  // one texture (one cube)
        b.u32(1);
    }

    const int nc = pyramid.channels();
    for (const MipPyramid* surface : surfaces)
        for (int k = 0; k < pyramid.levels(); ++k) {
            const MipLevel& l = pyramid.level(k);
            const size_t slice_texels = static_cast<size_t>(l.width) * l.height;
            for (int z = 0; z < l.depth; ++z) {
                encode_dds_slice(surface->data(k) + slice_texels * nc * z, l.width, l.height, nc, format,
                                 b.p);
                b.p += slice_bytes(k);
            }
        }
    return bytes;
}

}  // namespace

std::vector<uint8_t> encode_dds(const MipPyramid& pyramid, DdsFormat format) {
    return encode_surfaces({&pyramid}, format);
}

std::vector<uint8_t> encode_dds_cube(const std::vector<MipPyramid>& faces, DdsFormat format) {
    if (faces.size() != 6) throw std::invalid_argument("encode_dds_cube: a cube map has six faces");
    std::vector<const MipPyramid*> surfaces;
    for (const MipPyramid& f : faces) {
        const MipLevel& b = f.level(0);
        if (f.is_3d() || b.width != b.height || b.width != faces[0].level(0).width ||
            f.channels() != faces[0].channels() || f.levels() != faces[0].levels())
            throw std::invalid_argument("encode_dds_cube: the faces must be square 2D pyramids of one shape");
        surfaces.push_back(&f);
    }
    return encode_surfaces(surfaces, format);
}

}  // namespace texgraph
