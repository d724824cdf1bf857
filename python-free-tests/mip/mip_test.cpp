// Mip pyramids: layout and memory, the analytic facts every filter must keep (constants stay
// constant, means are kept, an impulse spreads with the filter's own weights, tiled levels
// still tile), alpha and normal maps, band-limited re-bakes, and the files they are written
// to (tiled mipmapped EXR/TIFF read back by OpenImageIO's texture system, DDS, level files).

#include <OpenImageIO/texture.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "bake/bake.hpp"
#include "image/color_space.hpp"
#include "image/image_io.hpp"
#include "mip/dds.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "mip/mip_test_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

using mip_test::kFilters;
using mip_test::kWraps;
using mip_test::random_image;

double level_mean(const MipPyramid& p, int k, int c) {
    const MipLevel& l = p.level(k);
    const int nc = p.channels();
    double sum = 0.0;
    const size_t texels = l.size / nc;
    for (size_t i = 0; i < texels; ++i) sum += p.data(k)[i * nc + c];
    return sum / static_cast<double>(texels);
}

MipOptions options(MipFilter f, WrapMode w) {
    MipOptions o;
    o.filter = f;
    o.wrap = w;
    return o;
}

TEST(MipLayout, LevelsHalveRoundingDownToOne) {
    const MipPyramid p(37, 10, 1, 2);
    ASSERT_EQ(p.levels(), 6);  // 37, 18, 9, 4, 2, 1
    const int widths[] = {37, 18, 9, 4, 2, 1}, heights[] = {10, 5, 2, 1, 1, 1};
    size_t offset = 0;
    for (int k = 0; k < p.levels(); ++k) {
        EXPECT_EQ(p.level(k).width, widths[k]) << k;
        EXPECT_EQ(p.level(k).height, heights[k]) << k;
        EXPECT_EQ(p.level(k).offset, offset) << "levels lie one after another";
        offset += p.level(k).size;
    }
    EXPECT_EQ(p.size(), offset);
    EXPECT_EQ(MipPyramid::level_count(37, 10), 6);
    EXPECT_EQ(MipPyramid::level_count(1, 1), 1);
    EXPECT_EQ(MipPyramid::level_count(4096, 4096), 13);
    EXPECT_EQ(MipPyramid::total_floats(37, 10, 1, 2), p.size());
}

TEST(MipLayout, OneBlockOfFourThirdsIn2DAndEightSeventhsIn3D) {
    const MipPyramid flat(1024, 1024, 1, 1);
    const double ratio2 = static_cast<double>(flat.size()) / flat.level(0).size;
    EXPECT_NEAR(ratio2, 4.0 / 3.0, 1e-6);
    EXPECT_LE(ratio2, 4.0 / 3.0);
    const MipPyramid solid(64, 64, 64, 1);
    ASSERT_EQ(solid.levels(), 7);
    EXPECT_EQ(solid.level(1).depth, 32);
    const double ratio3 = static_cast<double>(solid.size()) / solid.level(0).size;
    EXPECT_NEAR(ratio3, 8.0 / 7.0, 1e-5);
    EXPECT_LE(ratio3, 8.0 / 7.0);
    // The levels are slices of the one block.
    EXPECT_EQ(solid.data(1), solid.block() + solid.level(0).size);
}

TEST(MipLayout, RejectsEmptySizes) { EXPECT_THROW(MipPyramid(0, 4, 1, 1), std::invalid_argument); }

TEST(MipFilters, ConstantStaysConstantAtEveryLevel) {
    for (MipFilter f : kFilters)
        for (WrapMode w : kWraps)
            for (auto [width, height] : {std::pair{64, 64}, std::pair{37, 20}, std::pair{5, 1}}) {
                Image img(width, height, 3);
                for (size_t i = 0; i < img.size(); ++i)
                    img.data()[i] = 0.3f + 0.1f * static_cast<float>(i % 3);
                const MipPyramid p = build_mip_pyramid(img, options(f, w));
                for (int k = 1; k < p.levels(); ++k)
                    for (size_t i = 0; i < p.level(k).size; ++i)
                        ASSERT_NEAR(p.data(k)[i], 0.3f + 0.1f * static_cast<float>(i % 3), 2e-6)
                            << mip_filter_name(f) << " " << wrap_mode_name(w) << " " << width << "x" << height
                            << " level " << k;
            }
}

TEST(MipFilters, EveryLevelKeepsTheBaseMean) {
    // Repeat wrap and power-of-two sizes: each source texel contributes equally, for every
    // filter. Box integrates texel areas, so it keeps the mean for odd sizes too.
    const Image img = random_image(64, 32, 2, 7);
    for (MipFilter f : kFilters) {
        const MipPyramid p = build_mip_pyramid(img, options(f, WrapMode::Repeat));
        for (int c = 0; c < 2; ++c)
            for (int k = 1; k < p.levels(); ++k)
                EXPECT_NEAR(level_mean(p, k, c), level_mean(p, 0, c), 2e-6) << mip_filter_name(f) << " " << k;
    }
    const Image odd = random_image(45, 27, 1, 8);
    for (WrapMode w : kWraps) {
        const MipPyramid p = build_mip_pyramid(odd, options(MipFilter::Box, w));
        for (int k = 1; k < p.levels(); ++k) EXPECT_NEAR(level_mean(p, k, 0), level_mean(p, 0, 0), 2e-6) << k;
    }
}

/// The weights of destination texels j = 0..m-1 for source texel `src` of an axis of n
/// texels halved to m, from the filter formulas written out again here.
std::vector<double> expected_weights(MipFilter f, int n, int src) {
    const int m = n / 2;
    auto kernel = [f](double x) {
        const double ax = std::fabs(x);
        auto sinc = [](double t) { return t == 0.0 ? 1.0 : std::sin(M_PI * t) / (M_PI * t); };
        switch (f) {
            case MipFilter::Triangle:
                return ax < 1.0 ? 1.0 - ax : 0.0;
            case MipFilter::Lanczos3:
                return ax < 3.0 ? sinc(x) * sinc(x / 3.0) : 0.0;
            default:
                return ax < 0.5 ? 1.0 : 0.0;
        }
    };
    std::vector<double> w(static_cast<size_t>(m));
    for (int j = 0; j < m; ++j) {
        // Destination texel j sits at source position 2j + 1; source texel i at i + 0.5.
        double sum = 0.0, mine = 0.0;
        for (int i = -8; i < n + 8; ++i) {
            const double k = kernel((i + 0.5 - (2.0 * j + 1.0)) / 2.0);
            sum += k;
            if (((i % n) + n) % n == src) mine += k;
        }
        w[static_cast<size_t>(j)] = mine / sum;
    }
    return w;
}

TEST(MipFilters, AnImpulseSpreadsWithTheFiltersWeights) {
    constexpr int kSide = 16;
    const int x0 = 7, y0 = 9;
    Image img(kSide, kSide, 1);
    *img.pixel(x0, y0) = 1.0f;
    for (MipFilter f : {MipFilter::Box, MipFilter::Triangle, MipFilter::Lanczos3}) {
        const MipPyramid p = build_mip_pyramid(img, options(f, WrapMode::Repeat));
        const auto wx = expected_weights(f, kSide, x0), wy = expected_weights(f, kSide, y0);
        const int m = kSide / 2;
        for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x)
                EXPECT_NEAR(p.data(1)[y * m + x], wx[static_cast<size_t>(x)] * wy[static_cast<size_t>(y)],
                            1e-6)
                    << mip_filter_name(f) << " at " << x << "," << y;
    }
    // Box on an even size is the 2x2 average: the impulse lands on one texel at 1/4.
    const MipPyramid box = build_mip_pyramid(img, options(MipFilter::Box, WrapMode::Repeat));
    EXPECT_FLOAT_EQ(box.data(1)[(y0 / 2) * (kSide / 2) + x0 / 2], 0.25f);
}

TEST(MipFilters, KaiserIsAWindowedSinc) {
    EXPECT_DOUBLE_EQ(mip_filter_weight(MipFilter::Kaiser, 0.0), 1.0);
    for (double x : {1.0, 2.0, -1.0}) EXPECT_NEAR(mip_filter_weight(MipFilter::Kaiser, x), 0.0, 1e-12) << x;
    EXPECT_GT(mip_filter_weight(MipFilter::Kaiser, 0.5), 0.5);
    EXPECT_LT(mip_filter_weight(MipFilter::Kaiser, 1.5), 0.0);  // the first negative lobe
    EXPECT_EQ(mip_filter_weight(MipFilter::Kaiser, 3.01), 0.0);
}

/// img shifted cyclically by (dx, dy).
Image shifted(const Image& img, int dx, int dy) {
    Image out(img.width(), img.height(), img.channels());
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            std::copy_n(img.pixel(x, y), img.channels(),
                        out.pixel((x + dx) % img.width(), (y + dy) % img.height()));
    return out;
}

TEST(MipFilters, RepeatLevelsOfATiledTextureStillTile) {
    // With repeat wrap the pyramid commutes with cyclic shifts: no level has a seam where
    // the tile edges meet.
    const Image img = random_image(64, 64, 1, 3);
    for (MipFilter f : kFilters) {
        const MipPyramid a = build_mip_pyramid(img, options(f, WrapMode::Repeat));
        const MipPyramid b = build_mip_pyramid(shifted(img, 24, 40), options(f, WrapMode::Repeat));
        for (int k = 1; k <= 3; ++k) {
            const Image la = a.image(k), lb = b.image(k);
            const Image moved = shifted(la, 24 >> k, 40 >> k);
            for (size_t i = 0; i < la.size(); ++i)
                ASSERT_NEAR(moved.data()[i], lb.data()[i], 2e-6) << mip_filter_name(f) << " level " << k;
        }
    }
    // Clamp does not commute: the same check finds the seam.
    const MipPyramid a = build_mip_pyramid(img, options(MipFilter::Lanczos3, WrapMode::Clamp));
    const MipPyramid b =
        build_mip_pyramid(shifted(img, 24, 40), options(MipFilter::Lanczos3, WrapMode::Clamp));
    const Image moved = shifted(a.image(1), 12, 20), lb = b.image(1);
    double worst = 0.0;
    for (size_t i = 0; i < lb.size(); ++i)
        worst = std::max(worst, std::fabs(double(moved.data()[i]) - lb.data()[i]));
    EXPECT_GT(worst, 1e-3);
}

TEST(MipFilters, WrapModesFoldIndices) {
    EXPECT_EQ(wrap_index(-1, 4, WrapMode::Repeat), 3);
    EXPECT_EQ(wrap_index(9, 4, WrapMode::Repeat), 1);
    EXPECT_EQ(wrap_index(-3, 4, WrapMode::Clamp), 0);
    EXPECT_EQ(wrap_index(7, 4, WrapMode::Clamp), 3);
    EXPECT_EQ(wrap_index(-1, 4, WrapMode::Mirror), 0);
    EXPECT_EQ(wrap_index(-2, 4, WrapMode::Mirror), 1);
    EXPECT_EQ(wrap_index(4, 4, WrapMode::Mirror), 3);
    EXPECT_EQ(wrap_index(8, 4, WrapMode::Mirror), 0);
}

TEST(MipFilters, ResultsDoNotDependOnTheThreadCount) {
    const Image img = random_image(96, 80, 4, 11);
    MipOptions one = options(MipFilter::Lanczos3, WrapMode::Mirror), two = one;
    one.threads = 1;
    two.threads = 2;
    const MipPyramid a = build_mip_pyramid(img, one), b = build_mip_pyramid(img, two);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.block(), b.block(), a.size() * sizeof(float)), 0);
}

TEST(MipFilters, TransparentTexelsDoNotBleedTheirColour) {
    // Left half opaque red, right half fully transparent green.
    Image img(16, 16, 4);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            float* p = img.pixel(x, y);
            if (x < 8) {
                p[0] = 1.0f;
                p[3] = 1.0f;
            } else {
                p[1] = 1.0f;
            }
        }
    MipOptions o = options(MipFilter::Triangle, WrapMode::Clamp);
    o.alpha_channel = 3;
    const MipPyramid p = build_mip_pyramid(img, o);
    const Image l1 = p.image(1);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            const float* t = l1.pixel(x, y);
            if (t[3] > 0.0f) {
                EXPECT_NEAR(t[0], 1.0f, 1e-5) << x;
                EXPECT_NEAR(t[1], 0.0f, 1e-6) << x;
            }
        }
    EXPECT_GT(l1.pixel(4, 4)[3], 0.0f);
    EXPECT_LT(l1.pixel(4, 4)[3], 1.0f);  // the edge column is partly covered
    // Level 0 is the input, bit for bit.
    EXPECT_EQ(std::memcmp(p.data(0), img.data(), img.size() * sizeof(float)), 0);
    // Without alpha handling the green bleeds in.
    o.alpha_channel = -1;
    EXPECT_GT(build_mip_pyramid(img, o).image(1).pixel(3, 4)[1], 0.1f);
}

TEST(MipFilters, NormalMapsAreRenormalisedAtEveryLevel) {
    std::mt19937 rng(5);
    std::normal_distribution<float> g;
    Image img(32, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            float n[3] = {g(rng), g(rng), std::fabs(g(rng)) + 0.2f};
            const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] = 0.5f * n[c] / len + 0.5f;
        }
    MipOptions o = options(MipFilter::Kaiser, WrapMode::Repeat);
    o.normal_map = true;
    const MipPyramid p = build_mip_pyramid(img, o);
    for (int k = 1; k < p.levels(); ++k)
        for (size_t i = 0; i < p.level(k).size; i += 3) {
            const float* t = p.data(k) + i;
            const float x = 2 * t[0] - 1, y = 2 * t[1] - 1, z = 2 * t[2] - 1;
            ASSERT_NEAR(x * x + y * y + z * z, 1.0f, 1e-5) << "level " << k;
        }
}

TEST(MipFilters, VolumesHalveInAllThreeAxes) {
    Volume v(8, 8, 8, 1);
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) *v.voxel(x, y, z) = static_cast<float>(z);  // a ramp along z
    const MipPyramid p = build_mip_pyramid(v, options(MipFilter::Box, WrapMode::Clamp));
    ASSERT_EQ(p.levels(), 4);
    EXPECT_EQ(p.level(1).depth, 4);
    // Box: slice k of level 1 averages slices 2k and 2k + 1.
    for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(p.data(1)[static_cast<size_t>(k) * 16], 2.0f * k + 0.5f) << k;
    EXPECT_FLOAT_EQ(p.data(3)[0], 3.5f);
}

// ---- Band-limited re-bakes ----

std::string fbm_graph(int octaves, double scale = 1.0, const char* mode = "fbm") {
    std::string inner = std::string(R"("n": {"type": "perlin", "frequency": 8, "seed": 3},
        "f": {"type": ")") +
                        mode + R"(", "input": "n", "octaves": )" + std::to_string(octaves) + "}";
    if (scale != 1.0)
        inner += R"(, "t": {"type": "transform", "input": "f", "scale": )" + std::to_string(scale) + "}";
    return R"({"texgraph": 1, "nodes": {)" + inner + R"(}, "outputs": {"out": ")" +
           (scale != 1.0 ? "t" : "f") + "\"}}";
}

Image plain_bake(const Program& p, int side) {
    BakeOptions o;
    o.width = o.height = side;
    return bake_2d(p, o)[0].image;
}

bool same_pixels(const float* a, const Image& b) {
    return std::memcmp(a, b.data(), b.size() * sizeof(float)) == 0;
}

TEST(MipRebake, EachLevelKeepsTheOctavesItsSpacingCarries) {
    // Octave frequencies 8, 16, 32, 64 cycles per unit. A level of side S keeps an octave
    // whole up to S / 4 cycles and drops it from S / 2: 256 keeps all four, 128 three,
    // 64 two, 32 one.
    const auto rebaked = test::compile_ok(fbm_graph(4));
    BakeOptions o;
    o.width = o.height = 256;
    const auto pyramids = bake_2d_pyramids(*rebaked, o);
    ASSERT_EQ(pyramids.size(), 1u);
    const MipPyramid& p = pyramids[0].pyramid;
    ASSERT_EQ(p.levels(), 9);
    EXPECT_TRUE(same_pixels(p.data(0), plain_bake(*test::compile_ok(fbm_graph(4)), 256)));
    EXPECT_TRUE(same_pixels(p.data(1), plain_bake(*test::compile_ok(fbm_graph(3)), 128)));
    EXPECT_TRUE(same_pixels(p.data(2), plain_bake(*test::compile_ok(fbm_graph(2)), 64)));
    EXPECT_TRUE(same_pixels(p.data(3), plain_bake(*test::compile_ok(fbm_graph(1)), 32)));
    // At 16 even octave 0 (8 cycles) is at Nyquist: an fBm of zero-mean noise fades to 0.
    for (size_t i = 0; i < p.level(4).size; ++i) ASSERT_EQ(p.data(4)[i], 0.0f);
}

TEST(MipRebake, ScalesUpstreamMoveTheLimit) {
    // The transform repeats the fBm twice, doubling every frequency: 128 keeps two octaves.
    const auto g = test::compile_ok(fbm_graph(4, 0.5));
    BakeOptions o;
    o.width = o.height = 128;
    const auto p = bake_2d_pyramids(*g, o);
    EXPECT_TRUE(same_pixels(p[0].pyramid.data(0), plain_bake(*test::compile_ok(fbm_graph(2, 0.5)), 128)));
}

TEST(MipRebake, TurbulenceFadesToItsMeanNotToBlack) {
    const auto g = test::compile_ok(fbm_graph(1, 1.0, "turbulence"));
    BakeOptions o;
    o.width = o.height = 64;
    const auto p = bake_2d_pyramids(*g, o);
    const MipPyramid& m = p[0].pyramid;
    // Side 16: the only octave (8 cycles) is dropped, replaced by E|noise|.
    const double plain_mean = [&] {
        const Image img = plain_bake(*g, 64);
        double s = 0;
        for (size_t i = 0; i < img.size(); ++i) s += img.data()[i];
        return s / static_cast<double>(img.size());
    }();
    for (size_t i = 0; i < m.level(2).size; ++i) ASSERT_NEAR(m.data(2)[i], 0.2039f, 1e-6);
    EXPECT_NEAR(plain_mean, 0.2039, 0.03);
}

// ---- Files ----

MipPyramid gradient_pyramid(int side, int nc, WrapMode wrap) {
    Image img(side, side, nc);
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x)
            for (int c = 0; c < nc; ++c)
                img.pixel(x, y)[c] = (static_cast<float>(x) + 2.0f * y + 17.0f * c) / (4.0f * side + 64.0f);
    return build_mip_pyramid(img, options(MipFilter::Triangle, wrap));
}

bool write_pyramid(const MipPyramid& p, const std::string& path, const MipWriteOptions& o,
                   std::vector<std::string>& written) {
    WriteTransaction t;
    std::string error;
    const bool ok = write_mip_pyramid(t, p, path, o, written, error) && t.commit(error);
    EXPECT_TRUE(ok) << error;
    return ok;
}

TEST(MipFiles, TiledMipmappedExrAndTiffListEveryLevel) {
    const std::string dir = test::temp_dir();
    const MipPyramid p = gradient_pyramid(64, 3, WrapMode::Repeat);
    for (const char* ext : {".exr", ".tif"}) {
        const std::string path = dir + "/tex" + ext;
        MipWriteOptions o;
        o.file.depth = BitDepth::Float;
        o.wrap = WrapMode::Repeat;
        std::vector<std::string> written;
        ASSERT_TRUE(write_pyramid(p, path, o, written));
        EXPECT_EQ(written, std::vector<std::string>{path});
        std::string error;
        const auto info = read_image_info(path, error);
        ASSERT_TRUE(info) << error;
        EXPECT_EQ(info->mip_levels, 7) << ext;
        EXPECT_EQ(info->tile_width, 64) << ext;
        EXPECT_EQ(info->wrapmodes, "periodic,periodic") << ext;
        EXPECT_EQ(info->textureformat, "Plain Texture") << ext;
        for (int k = 0; k < p.levels(); ++k) {
            const auto level = read_image_level(path, k, error);
            ASSERT_TRUE(level) << error;
            ASSERT_EQ(level->width(), p.level(k).width);
            EXPECT_EQ(std::memcmp(level->data(), p.data(k), p.level(k).size * sizeof(float)), 0) << ext << k;
        }
    }
}

TEST(MipFiles, OpenImageIOsTextureSystemSamplesTheLevels) {
    const std::string path = test::temp_dir() + "/tex.exr";
    const MipPyramid p = gradient_pyramid(64, 1, WrapMode::Repeat);
    MipWriteOptions o;
    o.file.depth = BitDepth::Float;
    std::vector<std::string> written;
    ASSERT_TRUE(write_pyramid(p, path, o, written));

    // The shared texture system, never destroyed: OpenImageIO 2.4's TextureSystem::destroy
    // deletes through the wrong type (AddressSanitizer reports new-delete-type-mismatch).
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
    int resolution[2] = {0, 0};
    ASSERT_TRUE(ts->get_texture_info(OIIO::ustring(path), 0, OIIO::ustring("resolution"),
                                     OIIO::TypeDesc(OIIO::TypeDesc::INT, 2), resolution));
    EXPECT_EQ(resolution[0], 64);
    OIIO::TextureOpt opt;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    opt.mipmode = OIIO::TextureOpt::MipModeOneLevel;
    // At texel (10, 20)'s centre with zero derivatives: level 0's texel exactly.
    float v = -1.0f;
    ASSERT_TRUE(ts->texture(OIIO::ustring(path), opt, 10.5f / 64, 20.5f / 64, 0, 0, 0, 0, 1, &v));
    EXPECT_NEAR(v, p.data(0)[20 * 64 + 10], 1e-6);
    // A footprint of 8 texels selects level 3: the value of its texel.
    opt.mipmode = OIIO::TextureOpt::MipModeOneLevel;
    v = -1.0f;
    ASSERT_TRUE(ts->texture(OIIO::ustring(path), opt, 2.5f / 8, 5.5f / 8, 8.0f / 64, 0, 0, 8.0f / 64, 1, &v));
    EXPECT_NEAR(v, p.data(3)[5 * 8 + 2], 1e-6);
}

TEST(MipFiles, LevelFilesAreNamedByLevel) {
    const std::string dir = test::temp_dir();
    const MipPyramid p = gradient_pyramid(8, 1, WrapMode::Clamp);
    MipWriteOptions o;
    o.file.depth = BitDepth::U16;
    std::vector<std::string> written;
    ASSERT_TRUE(write_pyramid(p, dir + "/h.png", o, written));
    ASSERT_EQ(written.size(), 4u);
    EXPECT_EQ(written[3], dir + "/h.mip3.png");
    std::string error;
    const auto l2 = read_image(dir + "/h.mip2.png", error);
    ASSERT_TRUE(l2) << error;
    EXPECT_EQ(l2->width(), 2);
    EXPECT_NEAR(l2->data()[3], p.data(2)[3], 1.0 / 65535);
    EXPECT_EQ(level_file_name("a/b.c.exr", 12), "a/b.c.mip12.exr");
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    return b[at] | b[at + 1] << 8 | b[at + 2] << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
}

TEST(MipFiles, DdsHeadersDescribeTheChain) {
    const MipPyramid p = gradient_pyramid(16, 3, WrapMode::Repeat);
    const size_t texels = p.size() / 3;  // 16^2 + 8^2 + ... + 1
    struct Case {
        DdsFormat format;
        size_t texel_bytes;
        bool dx10;
    };
    for (const Case c : {Case{DdsFormat::Rgba8, 4, false}, Case{DdsFormat::Rgba8Srgb, 4, true},
                         Case{DdsFormat::Rgba16f, 8, false}}) {
        const std::vector<uint8_t> b = encode_dds(p, c.format);
        const size_t header = 128 + (c.dx10 ? 20 : 0);
        ASSERT_EQ(b.size(), header + texels * c.texel_bytes) << dds_format_name(c.format);
        EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "DDS ");
        EXPECT_EQ(u32(b, 4), 124u);
        EXPECT_EQ(u32(b, 12), 16u);                  // height
        EXPECT_EQ(u32(b, 16), 16u);                  // width
        EXPECT_EQ(u32(b, 20), 16u * c.texel_bytes);  // pitch
        EXPECT_EQ(u32(b, 28), 5u);                   // mip count
        EXPECT_NE(u32(b, 108) & 0x400000u, 0u);      // DDSCAPS_MIPMAP
        if (c.dx10) {
            EXPECT_EQ(std::string(b.begin() + 84, b.begin() + 88), "DX10");
            EXPECT_EQ(u32(b, 128), 29u);  // DXGI_FORMAT_R8G8B8A8_UNORM_SRGB
            EXPECT_EQ(u32(b, 132), 3u);   // a 2D texture
        }
    }
    // sRGB data is encoded with the sRGB curve; alpha stays linear and opaque.
    const std::vector<uint8_t> s = encode_dds(p, DdsFormat::Rgba8Srgb);
    EXPECT_EQ(s[148], static_cast<uint8_t>(srgb_encode(p.data(0)[0]) * 255.0f + 0.5f));
    EXPECT_EQ(s[151], 255);
    // Half floats: the first texel's red.
    const std::vector<uint8_t> h = encode_dds(p, DdsFormat::Rgba16f);
    EXPECT_EQ(u32(h, 84), 113u);  // D3DFMT_A16B16G16R16F
}

TEST(MipFiles, DdsVolumeTexturesCarryDepthAndEveryLevel) {
    Volume v(8, 4, 2, 1);
    for (size_t i = 0; i < v.size(); ++i) v.data()[i] = static_cast<float>(i) / static_cast<float>(v.size());
    const MipPyramid p = build_mip_pyramid(v, options(MipFilter::Box, WrapMode::Clamp));
    ASSERT_EQ(p.levels(), 4);  // 8x4x2, 4x2x1, 2x1x1, 1x1x1
    const std::vector<uint8_t> b = encode_dds(p, DdsFormat::R16);
    EXPECT_EQ(b.size(), 128u + 2u * (64 + 8 + 2 + 1));
    EXPECT_EQ(u32(b, 24), 2u);             // depth
    EXPECT_NE(u32(b, 8) & 0x800000u, 0u);  // DDSD_DEPTH
    EXPECT_EQ(u32(b, 112), 0x200000u);     // DDSCAPS2_VOLUME
    EXPECT_EQ(u32(b, 80), 0x20000u);       // DDPF_LUMINANCE
    // The first 16-bit texel of level 1 follows the 64 of level 0.
    const uint16_t first = static_cast<uint16_t>(b[128 + 128] | b[128 + 129] << 8);
    EXPECT_EQ(first, static_cast<uint16_t>(p.data(1)[0] * 65535.0f + 0.5f));
}

TEST(MipFiles, OpenImageIOReadsTheLegacyDdsFormats) {
    const std::string dir = test::temp_dir();
    const MipPyramid p = gradient_pyramid(32, 4, WrapMode::Repeat);
    MipWriteOptions o;
    o.dds = DdsFormat::Rgba8;
    std::vector<std::string> written;
    ASSERT_TRUE(write_pyramid(p, dir + "/t.dds", o, written));
    std::string error;
    const auto info = read_image_info(dir + "/t.dds", error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->mip_levels, 6);
    for (int k : {0, 2, 5}) {
        const auto level = read_image_level(dir + "/t.dds", k, error);
        ASSERT_TRUE(level) << error;
        ASSERT_EQ(level->width(), p.level(k).width);
        ASSERT_EQ(level->channels(), 4);
        for (size_t i = 0; i < level->size(); ++i)
            ASSERT_NEAR(level->data()[i], p.data(k)[i], 0.5 / 255 + 1e-6) << "level " << k;
    }
}

TEST(MipFiles, VolumesGoOnlyToDds) {
    const MipPyramid p(4, 4, 4, 1);
    WriteTransaction t;
    std::vector<std::string> written;
    std::string error;
    EXPECT_FALSE(write_mip_pyramid(t, p, test::temp_dir() + "/v.exr", {}, written, error));
    EXPECT_NE(error.find("only be written as DDS"), std::string::npos) << error;
}

}  // namespace
}  // namespace texgraph
