// Block-compressed DDS (lib/mip/dds.cpp, BC1-BC5 through libsquish): files that OpenImageIO's
// DDS reader (an independent decoder) reads back, level by level, close to the source, with
// the quality docs/mipmaps.md states (PSNR per format on the gallery's textures, per channel
// for BC4/BC5, and the mean angular error of BC5 normal maps); and the sRGB variants hold the
// blocks of the sRGB-encoded colour under a DX10 header naming the _SRGB format.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "image/color_space.hpp"
#include "image/image_io.hpp"
#include "mip/bc_sources.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::quote;

using bc_test::single_level;
using bc_test::sources;
using bc_test::stored;

fs::path write_dds(const MipPyramid& p, DdsFormat f, const std::string& name) {
    const fs::path path = fs::path(test::temp_dir()) / (name + ".dds");
    const std::vector<uint8_t> bytes = encode_dds(p, f);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return path;
}

/// PSNR (peak 1) of channels [c0, c0 + n) of `b` against `a`, both with their own channel counts.
double psnr(const Image& a, int a_c0, const Image& b, int b_c0, int n) {
    double se = 0;
    const size_t texels = static_cast<size_t>(a.width()) * a.height();
    for (size_t i = 0; i < texels; ++i)
        for (int c = 0; c < n; ++c) {
            const double d = a.data()[i * a.channels() + a_c0 + c] - b.data()[i * b.channels() + b_c0 + c];
            se += d * d;
        }
    const double mse = se / static_cast<double>(texels * n);
    return mse == 0 ? 200.0 : 10 * std::log10(1 / mse);
}

TEST(DdsBlockCompression, DecodesCloseToTheSourceWithTheDocumentedQuality) {
    struct Case {
        std::string texture;
        DdsFormat format;
        int channels;     // compared: RGB (3) or one/two channels
        double min_psnr;  // per channel for BC4 and BC5
    };
    // The floors sit a little below the figures measured (docs/mipmaps.md#block-compressed-dds).
    const std::vector<Case> cases = {
        {"stone_material_albedo", DdsFormat::Bc1, 3, 34.0},
        {"marble_albedo", DdsFormat::Bc1, 3, 37.0},
        {"wood_albedo", DdsFormat::Bc1, 3, 38.0},
        {"stone_material_albedo", DdsFormat::Bc3, 3, 34.0},
        {"marble_albedo", DdsFormat::Bc3, 3, 37.0},
        {"wood_albedo", DdsFormat::Bc3, 3, 38.0},
        {"stone_material_roughness", DdsFormat::Bc4, 1, 42.0},
        {"stone_material_ao", DdsFormat::Bc4, 1, 42.5},
        {"stone_material_height", DdsFormat::Bc4, 1, 36.5},
        {"stone_material_normal", DdsFormat::Bc5, 2, 38.5},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.texture + " " + dds_format_name(c.format));
        const Image src = stored(sources() / (c.texture + ".png"));
        const fs::path dds =
            write_dds(single_level(src), c.format, c.texture + "_" + dds_format_name(c.format));
        const Image got = stored(dds);
        ASSERT_EQ(got.width(), src.width());
        ASSERT_EQ(got.height(), src.height());
        if (c.channels == 3) {
            const double p = psnr(src, 0, got, 0, 3);
            std::printf("%-26s %-5s RGB %.2f dB\n", c.texture.c_str(), dds_format_name(c.format), p);
            EXPECT_GE(p, c.min_psnr);
        } else {
            for (int ch = 0; ch < c.channels; ++ch) {
                const double p = psnr(src, ch, got, ch, 1);
                std::printf("%-26s %-5s %c   %.2f dB\n", c.texture.c_str(), dds_format_name(c.format),
                            "RG"[ch], p);
                EXPECT_GE(p, c.min_psnr);
            }
        }
        if (c.format == DdsFormat::Bc5) {
            // The normal's direction, z rebuilt from x and y as engines do.
            double sum = 0, worst = 0;
            const size_t texels = static_cast<size_t>(src.width()) * src.height();
            for (size_t i = 0; i < texels; ++i) {
                const float* s = src.data() + i * src.channels();
                const float* g = got.data() + i * got.channels();
                double n[3] = {2.0 * s[0] - 1, 2.0 * s[1] - 1, 2.0 * s[2] - 1};
                const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                const double x = 2.0 * g[0] - 1, y = 2.0 * g[1] - 1,
                             z = std::sqrt(std::max(0.0, 1 - x * x - y * y));
                const double d = std::clamp(
                    (n[0] * x + n[1] * y + n[2] * z) / len / std::sqrt(x * x + y * y + z * z), -1.0, 1.0);
                const double deg = std::acos(d) * 180 / 3.14159265358979;
                sum += deg;
                worst = std::max(worst, deg);
            }
            std::printf("%-26s bc5   mean angular error %.3f deg, max %.2f deg\n", c.texture.c_str(),
                        sum / static_cast<double>(texels), worst);
            EXPECT_LE(sum / static_cast<double>(texels), 1.6);
        }
    }
}

TEST(DdsBlockCompression, SrgbVariantsHoldTheBlocksOfTheEncodedColourUnderADx10Header) {
    // OpenImageIO 2.4 reads no DX10 header; the blocks are compared instead: bc1_srgb of the
    // linear colour is bc1 of its sRGB encoding, byte for byte, after a header naming 72 / 78.
    const Image encoded = stored(sources() / "marble_albedo.png");
    Image linear = encoded;
    for (size_t i = 0; i < linear.size(); ++i) linear.data()[i] = srgb_decode(encoded.data()[i]);
    for (const auto& [srgb, plain, dxgi] : {std::tuple{DdsFormat::Bc1Srgb, DdsFormat::Bc1, 72u},
                                            std::tuple{DdsFormat::Bc3Srgb, DdsFormat::Bc3, 78u}}) {
        SCOPED_TRACE(dds_format_name(srgb));
        const std::vector<uint8_t> a = encode_dds(single_level(linear), srgb);
        const std::vector<uint8_t> b = encode_dds(single_level(encoded), plain);
        ASSERT_EQ(a.size(), b.size() + 20);
        EXPECT_EQ(std::string(a.begin() + 84, a.begin() + 88), "DX10");
        EXPECT_EQ(a[128] | a[129] << 8, static_cast<int>(dxgi));
        EXPECT_EQ(std::string(b.begin() + 84, b.begin() + 88), plain == DdsFormat::Bc1 ? "DXT1" : "DXT5");
        EXPECT_TRUE(std::equal(a.begin() + 148, a.end(), b.begin() + 128));
    }
}

TEST(DdsBlockCompression, CompressesEveryLevelOfAChainDownToOneTexel) {
    // texgraph mip into a BC1 DDS: every level down to 1x1 (levels under 4x4 padded to a
    // block), each decoded by OpenImageIO close to the level texgraph made.
    const std::string dir = test::temp_dir();
    const fs::path src = sources() / "wood_albedo.png";
    std::string log;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " mip " + quote(src.string()) + " -o " +
                                    quote(dir + "/w.dds") + " --dds-format bc1 -q",
                                &log),
              0)
        << log;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " mip " + quote(src.string()) + " -o " +
                                    quote(dir + "/w.dds") + " --dds-format bc4 -q",
                                &log),
              2);
    EXPECT_NE(log.find("/w.dds: --dds-format bc4 holds one channel, and " + src.string() + " has 3"),
              std::string::npos)
        << log;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " mip " + quote(src.string()) + " -o " +
                                    quote(dir + "/w.dds") + " --dds-format bc1 -q",
                                &log),
              0)
        << log;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " mip " + quote(src.string()) + " -o " +
                                    quote(dir + "/ref.dds") + " --dds-format rgba8 -q",
                                &log),
              0)
        << log;
    std::string error;
    const auto info = read_image_info(dir + "/w.dds", error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->mip_levels, 9);  // 256 ... 1
    const std::string bytes = test::read_file(dir + "/w.dds");
    size_t expected = 128;
    for (int side = 256; side >= 1; side /= 2)
        expected += static_cast<size_t>((side + 3) / 4) * ((side + 3) / 4) * 8;
    EXPECT_EQ(bytes.size(), expected);
    for (int k = 0; k < 9; ++k) {
        SCOPED_TRACE(k);
        const auto a = read_image_level(dir + "/w.dds", k, error);
        ASSERT_TRUE(a) << error;
        EXPECT_EQ(a->width(), 256 >> k);
        if (k > 6) continue;  // 2x2 and 1x1: a padded block each, decoded but not compared
        // Against the same level uncompressed (rgba8: linear bytes, as bc1 holds them).
        const auto r = read_image_level(dir + "/ref.dds", k, error);
        ASSERT_TRUE(r) << error;
        EXPECT_GE(psnr(*r, 0, *a, 0, 3), 30.0);
    }
}

}  // namespace
}  // namespace texgraph
