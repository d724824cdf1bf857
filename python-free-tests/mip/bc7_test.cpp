// BC7 (lib/mip/bc7.cpp, texgraph's own encoder) and block-compressed DDS levels, slices and
// edges, decoded by an independent decoder: Mesa's OpenGL (llvmpipe) through
// clients/gl_decode.cpp, since Debian 12's OpenImageIO 2.4 reads no BC7. BC1 is decoded by
// OpenImageIO's DDS reader as in dds_bc_test.cpp. The figures are in docs/mipmaps.md.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_util.hpp"
#include "gl_decoder.hpp"
#include "image/color_space.hpp"
#include "image/image_io.hpp"
#include "mip/bc7.hpp"
#include "mip/bc_sources.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"
#include "parallel/parallel.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

/// Skips the test where the Mesa decoder was not built, unless CI requires it.
#define REQUIRE_GL_DECODER()                                                                     \
    do {                                                                                         \
        if (test::gl_decode_binary().empty()) {                                                  \
            const char* req = std::getenv("TEXGRAPH_REQUIRE_GL_DECODER");                        \
            if (req && std::string(req) == "1") FAIL() << "texgraph_gl_decode was not built";    \
            GTEST_SKIP() << "no OpenGL/EGL development files: texgraph_gl_decode was not built"; \
        }                                                                                        \
    } while (0)

using bc_test::single_level;
using bc_test::sources;
using bc_test::stored;

fs::path write_file(const std::vector<uint8_t>& bytes, const std::string& name) {
    const fs::path path = fs::path(test::temp_dir()) / name;
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return path;
}

/// Every level (and slice) of a DDS file as Mesa decodes it: RGBA images, level 0 first.
std::vector<Image> mesa_decode(const fs::path& dds) {
    const fs::path out = dds.string() + ".decoded";
    std::string log;
    const int rc = test::run_command(test::quote(test::gl_decode_binary()) + " " + test::quote(dds.string()) +
                                         " " + test::quote(out.string()),
                                     &log);
    EXPECT_EQ(rc, 0) << log;
    std::vector<Image> levels;
    std::ifstream in(out, std::ios::binary);
    uint32_t size[2];
    while (in.read(reinterpret_cast<char*>(size), sizeof size)) {
        Image img(static_cast<int>(size[0]), static_cast<int>(size[1]), 4);
        in.read(reinterpret_cast<char*>(img.data()),
                static_cast<std::streamsize>(img.size() * sizeof(float)));
        levels.push_back(std::move(img));
    }
    return levels;
}

/// PSNR (peak 1) of channels [0, n) of `b` against `a`.
double psnr(const Image& a, const Image& b, int n, int c0 = 0) {
    double se = 0;
    const size_t texels = static_cast<size_t>(a.width()) * a.height();
    for (size_t i = 0; i < texels; ++i)
        for (int c = c0; c < c0 + n; ++c) {
            const double d = a.data()[i * a.channels() + c] - b.data()[i * b.channels() + c];
            se += d * d;
        }
    const double mse = se / static_cast<double>(texels * n);
    return mse == 0 ? 200.0 : 10 * std::log10(1 / mse);
}

/// The 16-byte blocks of a BC7 DDS (after its 148-byte header with the DX10 extension).
std::vector<int> mode_histogram(const std::vector<uint8_t>& dds) {
    std::vector<int> h(9, 0);
    for (size_t at = 148; at + 16 <= dds.size(); at += 16) h[bc7_block_mode(dds.data() + at) + 1]++;
    return h;
}

TEST(Bc7, BeatsBc1BySixDecibelsOnTheGalleryColourTextures) {
    REQUIRE_GL_DECODER();
    // The floors sit 1 dB below the figures measured (docs/mipmaps.md#block-compressed-dds).
    const std::pair<const char*, double> textures[] = {
        {"stone_material_albedo", 46.2}, {"marble_albedo", 47.2}, {"wood_albedo", 48.6}};
    for (const auto& [texture, floor] : textures) {
        SCOPED_TRACE(texture);
        const Image src = stored(sources() / (std::string(texture) + ".png"));
        const std::vector<uint8_t> bc7 = encode_dds(single_level(src), DdsFormat::Bc7);
        const std::vector<Image> got = mesa_decode(write_file(bc7, std::string(texture) + "_bc7.dds"));
        ASSERT_EQ(got.size(), 1u);
        ASSERT_EQ(got[0].width(), src.width());
        const double p7 = psnr(src, got[0], 3);
        // BC1 through libsquish, decoded by OpenImageIO.
        const Image bc1 = stored(
            write_file(encode_dds(single_level(src), DdsFormat::Bc1), std::string(texture) + "_bc1.dds"));
        const double p1 = psnr(src, bc1, 3);
        std::printf("%-24s bc1 %.2f dB  bc7 %.2f dB (RGB)\n", texture, p1, p7);
        EXPECT_GE(p7, p1 + 6.0);
        EXPECT_GE(p7, floor);
        // An opaque texture stays exactly opaque.
        for (size_t i = 0; i < static_cast<size_t>(src.width()) * src.height(); ++i)
            ASSERT_EQ(got[0].data()[i * 4 + 3], 1.0f) << "texel " << i;
    }
}

TEST(Bc7, EveryModeItEmitsDecodesCloseToTheSource) {
    REQUIRE_GL_DECODER();
    // An opaque colour texture, and the same colour under an alpha that varies on its own
    // (a second texture's red): mode 5's separate alpha indices.
    const Image colour = stored(sources() / "marble_albedo.png");
    const Image other = stored(sources() / "wood_albedo.png");
    Image rgba(colour.width(), colour.height(), 4);
    for (size_t i = 0; i < static_cast<size_t>(colour.width()) * colour.height(); ++i) {
        for (int c = 0; c < 3; ++c) rgba.data()[i * 4 + c] = colour.data()[i * 3 + c];
        rgba.data()[i * 4 + 3] = other.data()[i * 3];
    }
    struct Case {
        const char* name;
        const Image* src;
        unsigned modes;
        int mode;          // the mode that must be emitted
        double min_share;  // of the blocks
        double min_psnr;   // RGBA
    };
    const Case cases[] = {
        {"mode 6 alone, opaque", &colour, 1u << 6, 6, 1.0, 44.0},
        {"mode 6 alone, alpha", &rgba, 1u << 6, 6, 1.0, 35.0},
        {"mode 5 alone, opaque", &colour, 1u << 5, 5, 1.0, 38.0},
        {"mode 5 alone, alpha", &rgba, 1u << 5, 5, 1.0, 36.0},
        {"modes 1 and 6, every block searched", &colour, (1u << 1) | (1u << 6), 1, 0.05, 44.0},
        {"modes 3 and 6, every block searched", &colour, (1u << 3) | (1u << 6), 3, 0.3, 44.0},
        {"all, alpha", &rgba, (1u << 1) | (1u << 3) | (1u << 5) | (1u << 6), 5, 0.05, 38.0},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const Image& src = *c.src;
        // The file's header from encode_dds, its blocks from the options under test.
        std::vector<uint8_t> dds = encode_dds(single_level(src), DdsFormat::Bc7);
        std::vector<uint8_t> rgba8(static_cast<size_t>(src.width()) * src.height() * 4);
        for (size_t i = 0; i < rgba8.size(); ++i) {
            const size_t texel = i / 4, ch = i % 4;
            const float v =
                ch < static_cast<size_t>(src.channels()) ? src.data()[texel * src.channels() + ch] : 1.0f;
            rgba8[i] = static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
        }
        Bc7Options o;
        o.modes = c.modes;
        o.two_subset_mse = 0;
        const size_t strip = static_cast<size_t>(src.width() / 4) * 16;
        for (int s = 0; s < src.height() / 4; ++s)
            encode_bc7_strip(rgba8.data() + static_cast<size_t>(s) * 4 * src.width() * 4, src.width(), 4,
                             dds.data() + 148 + s * strip, o);
        const std::vector<int> h = mode_histogram(dds);
        const double blocks = static_cast<double>(src.width() / 4) * (src.height() / 4);
        std::printf("%-38s modes:", c.name);
        for (int m = 0; m < 8; ++m)
            if (h[m + 1]) std::printf(" %d: %d", m, h[m + 1]);
        for (int m = 0; m < 8; ++m) {
            if (!(c.modes >> m & 1) && m != 6) {
                EXPECT_EQ(h[m + 1], 0) << "mode " << m << " was not allowed";
            }
        }
        EXPECT_EQ(h[0], 0) << "reserved blocks";
        EXPECT_GE(h[c.mode + 1] / blocks, c.min_share) << "mode " << c.mode;
        const std::vector<Image> got = mesa_decode(write_file(dds, "modes.dds"));
        ASSERT_EQ(got.size(), 1u);
        Image expected(src.width(), src.height(), 4);
        for (size_t i = 0; i < rgba8.size(); ++i) expected.data()[i] = rgba8[i] / 255.0f;
        const double p = psnr(expected, got[0], 4);
        std::printf("  %.2f dB (RGBA)\n", p);
        EXPECT_GE(p, c.min_psnr);
    }
}

TEST(Bc7, SrgbHoldsTheBlocksOfTheEncodedColourUnderDxgi99) {
    const Image encoded = stored(sources() / "wood_albedo.png");
    Image linear = encoded;
    for (size_t i = 0; i < linear.size(); ++i) linear.data()[i] = srgb_decode(encoded.data()[i]);
    const std::vector<uint8_t> a = encode_dds(single_level(linear), DdsFormat::Bc7Srgb);
    const std::vector<uint8_t> b = encode_dds(single_level(encoded), DdsFormat::Bc7);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), 148u + 64 * 64 * 16);
    EXPECT_EQ(std::string(a.begin() + 84, a.begin() + 88), "DX10");
    EXPECT_EQ(a[128] | a[129] << 8, 99);
    EXPECT_EQ(b[128] | b[129] << 8, 98);
    EXPECT_TRUE(std::equal(a.begin() + 148, a.end(), b.begin() + 148));
}

TEST(Bc7, BytesDoNotDependOnTheThreadCount) {
    const Image src = stored(sources() / "stone_material_albedo.png");
    std::vector<uint8_t> one;
    parallel::Arena(1).execute([&] { one = encode_dds(single_level(src), DdsFormat::Bc7); });
    EXPECT_EQ(one, encode_dds(single_level(src), DdsFormat::Bc7));
}

TEST(DdsBlockLevels, EveryLevelAndEdgeBlockOfAnOddSizedChainDecodesClose) {
    REQUIRE_GL_DECODER();
    // 250x90 down to 1x1: edge blocks on the right and bottom of every level, levels under a
    // block padded; each level decoded by Mesa against the same level uncompressed.
    const Image src = stored(sources() / "marble_albedo.png");
    Image cut(250, 90, 3);
    for (int y = 0; y < 90; ++y)
        for (int x = 0; x < 250; ++x)
            for (int c = 0; c < 3; ++c) cut.data()[(y * 250 + x) * 3 + c] = src.data()[(y * 256 + x) * 3 + c];
    MipPyramid p(250, 90, 1, 3, 0);
    std::copy_n(cut.data(), cut.size(), p.data(0));
    fill_mip_levels(p, MipOptions{});
    for (DdsFormat f : {DdsFormat::Bc7, DdsFormat::Bc1, DdsFormat::Bc3}) {
        SCOPED_TRACE(dds_format_name(f));
        const std::vector<uint8_t> bytes = encode_dds(p, f);
        size_t expected = f == DdsFormat::Bc7 ? 148 : 128;
        for (int k = 0; k < p.levels(); ++k)
            expected += dds_slice_bytes(f, p.level(k).width, p.level(k).height);
        EXPECT_EQ(bytes.size(), expected);
        const std::vector<Image> got = mesa_decode(write_file(bytes, "odd.dds"));
        ASSERT_EQ(static_cast<int>(got.size()), p.levels());
        for (int k = 0; k < p.levels(); ++k) {
            SCOPED_TRACE(k);
            ASSERT_EQ(got[k].width(), p.level(k).width);
            ASSERT_EQ(got[k].height(), p.level(k).height);
            Image level(p.level(k).width, p.level(k).height, 3);
            for (size_t i = 0; i < level.size(); ++i)
                level.data()[i] = std::round(std::clamp(p.data(k)[i], 0.0f, 1.0f) * 255.0f) / 255.0f;
            EXPECT_GE(psnr(level, got[k], 3), f == DdsFormat::Bc7 ? 40.0 : 30.0);
        }
    }
}

TEST(DdsBlockLevels, VolumeSlicesAreCompressedOneByOne) {
    REQUIRE_GL_DECODER();
    // A 32x32x4 volume with its chain, in BC7 and BC4: every slice of every level decoded by
    // Mesa matches that slice (the slices differ, so a slice out of place would show).
    MipPyramid p(32, 32, 4, 1, 0);
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                p.data(0)[(z * 32 + y) * 32 + x] =
                    0.5f + 0.4f * std::sin(0.2f * x + 0.9f * z) * std::cos(0.15f * y - 0.5f * z);
    fill_mip_levels(p, MipOptions{});
    ASSERT_EQ(p.levels(), 6);
    for (DdsFormat f : {DdsFormat::Bc7, DdsFormat::Bc4}) {
        SCOPED_TRACE(dds_format_name(f));
        const std::vector<uint8_t> bytes = encode_dds(p, f);
        const std::vector<Image> got = mesa_decode(write_file(bytes, "volume.dds"));
        size_t n = 0;
        for (int k = 0; k < p.levels(); ++k) {
            const MipLevel& l = p.level(k);
            for (int z = 0; z < l.depth; ++z, ++n) {
                SCOPED_TRACE("level " + std::to_string(k) + " slice " + std::to_string(z));
                ASSERT_LT(n, got.size());
                ASSERT_EQ(got[n].width(), l.width);
                double se = 0;
                const size_t texels = static_cast<size_t>(l.width) * l.height;
                for (size_t i = 0; i < texels; ++i) {
                    const double d = got[n].data()[i * 4] - p.data(k)[texels * z + i];
                    se += d * d;
                }
                // BC4's 8-bit endpoints and 3-bit indices on the smooth small levels: about 36 dB.
                EXPECT_GE(10 * std::log10(texels / std::max(se, 1e-12)), f == DdsFormat::Bc7 ? 38.0 : 34.0);
            }
        }
        EXPECT_EQ(n, got.size());
    }
}

}  // namespace
}  // namespace texgraph
