// 2D bakes: pixel-centre convention, determinism, tiling across the image edges.

#include "bake/bake.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "test_util.hpp"

namespace texgraph {
namespace {

const char* kMarble = R"({"texgraph": 1, "nodes": {
    "base": {"type": "perlin", "frequency": 6, "seed": 7},
    "turb": {"type": "turbulence", "input": "base", "octaves": 6},
    "veins": {"type": "bands", "waves": [3, 1, 0], "distortion": "turb", "strength": 1.5},
    "albedo": {"type": "ramp", "input": "veins", "stops": [[0, [0.1, 0.1, 0.1]], [1, [0.9, 0.9, 0.85]]]}},
    "outputs": {"albedo": "albedo", "height": "turb"}})";

std::vector<BakedImage> bake(const Program& p, int w, int h, int threads = 0, int tile = 64,
                             size_t block = kMaxBlock) {
    BakeOptions o;
    o.width = w;
    o.height = h;
    o.threads = threads;
    o.tile_size = tile;
    o.block_size = block;
    return bake_2d(p, o);
}

/// A 3D bake of `o`'s grid on two threads in blocks of `block` against one on one thread,
/// bit for bit; returns the outputs' count.
size_t expect_volume_bits_across_threads(const Program& p, VolumeBakeOptions o, size_t block) {
    o.threads = 1;
    std::vector<BakedVolume> a, b;
    bake_3d(p, o, a);
    o.threads = 2;
    o.block_size = block;
    bake_3d(p, o, b);
    EXPECT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size() && k < b.size(); ++k)
        EXPECT_EQ(std::memcmp(a[k].volume.data(), b[k].volume.data(), a[k].volume.size() * sizeof(float)), 0)
            << "3D output " << k;
    return a.size();
}

TEST(Bake, EvaluatesAtPixelCentresWithRowZeroAtTheTop) {
    auto p = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {"p": {"type": "position"}},
                                  "outputs": {"p": "p"}})");
    ASSERT_TRUE(p);
    const auto r = bake(*p, 5, 3);
    const Image& img = r.at(0).image;
    ASSERT_EQ(img.channels(), 3);
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 5; ++i) {
            EXPECT_FLOAT_EQ(img.pixel(i, j)[0], (i + 0.5f) / 5);
            EXPECT_FLOAT_EQ(img.pixel(i, j)[1], (j + 0.5f) / 3);
            EXPECT_FLOAT_EQ(img.pixel(i, j)[2], 0.0f);
        }
}

TEST(Bake, BitIdenticalForAnyThreadCountTileAndBlockSize) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    const auto a = bake(*p, 200, 130, 1, 64, kMaxBlock);
    for (auto [threads, tile, block] : {std::tuple{2, 64, kMaxBlock}, std::tuple{2, 7, size_t{16}},
                                        std::tuple{1, 200, size_t{128}}, std::tuple{2, 1, size_t{32}}}) {
        const auto b = bake(*p, 200, 130, threads, tile, block);
        ASSERT_EQ(a.size(), b.size());
        for (size_t k = 0; k < a.size(); ++k)
            EXPECT_EQ(std::memcmp(a[k].image.data(), b[k].image.data(), a[k].image.size() * sizeof(float)), 0)
                << "threads " << threads << " tile " << tile << " block " << block << " output " << k;
    }
}

// The same on every instruction set the noise kernels were compiled for: rows of a bake
// take the kernels' row path, cut rows (small tiles and blocks) more often the per-lane path.
TEST(Bake, BitIdenticalForAnyTileAndBlockSizeOnEveryTarget) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    test::for_each_simd_target([&] {
        const auto a = bake(*p, 150, 40, 1, 150, kMaxBlock);
        for (auto [threads, tile, block] : {std::tuple{2, 7, size_t{16}}, std::tuple{1, 1, size_t{32}}}) {
            const auto b = bake(*p, 150, 40, threads, tile, block);
            ASSERT_EQ(a.size(), b.size());
            for (size_t k = 0; k < a.size(); ++k)
                EXPECT_EQ(
                    std::memcmp(a[k].image.data(), b[k].image.data(), a[k].image.size() * sizeof(float)), 0)
                    << "threads " << threads << " tile " << tile << " block " << block << " output " << k;
        }
        VolumeBakeOptions o;
        o.width = 37;
        o.height = 5;
        o.depth = 3;
        expect_volume_bits_across_threads(*p, o, 16);
    });
}

TEST(Bake, TileableBakeMatchesAcrossItsEdges) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    const int W = 256, H = 256;
    const auto baked = bake(*p, W, H);
    const Image& img = baked[1].image;  // height: turbulence
    // The step across the wrap (last column to first) is no larger than steps inside.
    double inside = 0, wrap_u = 0, wrap_v = 0;
    for (int j = 0; j < H; ++j) {
        for (int i = 0; i + 1 < W; ++i)
            inside = std::max(inside, double(std::fabs(img.pixel(i + 1, j)[0] - img.pixel(i, j)[0])));
        wrap_u = std::max(wrap_u, double(std::fabs(img.pixel(0, j)[0] - img.pixel(W - 1, j)[0])));
    }
    for (int i = 0; i < W; ++i)
        wrap_v = std::max(wrap_v, double(std::fabs(img.pixel(i, 0)[0] - img.pixel(i, H - 1)[0])));
    EXPECT_GT(inside, 0.01);
    EXPECT_LE(wrap_u, inside);
    EXPECT_LE(wrap_v, inside);
}

TEST(Bake, NonTileableBakeDoesNotWrap) {
    // The same noise with tiling off: the edges are unrelated (guards the test above).
    auto p = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "n": {"type": "perlin", "frequency": 6.5}}, "outputs": {"n": "n"}})");
    ASSERT_TRUE(p);
    const auto baked = bake(*p, 128, 128);
    const Image& img = baked[0].image;
    double wrap = 0, inside = 0;
    for (int j = 0; j < 128; ++j) {
        wrap = std::max(wrap, double(std::fabs(img.pixel(0, j)[0] - img.pixel(127, j)[0])));
        inside = std::max(inside, double(std::fabs(img.pixel(1, j)[0] - img.pixel(0, j)[0])));
    }
    EXPECT_GT(wrap, 2 * inside);
}

TEST(Bake, ImageIsTheZeroSliceOfTheVolume) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    const auto baked = bake(*p, 64, 64);
    const Image& img = baked[1].image;
    // Evaluate the same points as a 3D block (z given per point, no planar path).
    EvalContext ctx(*p);
    alignas(64) float x[64], y[64], z[64] = {};
    for (int j = 0; j < 64; ++j) {
        for (int i = 0; i < 64; ++i) {
            x[i] = (i + 0.5f) / 64;
            y[i] = (j + 0.5f) / 64;
        }
        const Value v = ctx.input(p->outputs()[1].source, ctx.block(x, y, z, 64));
        for (int i = 0; i < 64; ++i) ASSERT_NEAR(v.plane(0)[i], img.pixel(i, j)[0], 1e-5);
    }
}

TEST(Bake, SelectsOutputsByName) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    BakeOptions o;
    o.width = o.height = 16;
    o.outputs = {"height"};
    const auto r = bake_2d(*p, o);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].output->name, "height");
    o.outputs = {"nope"};
    EXPECT_THROW(bake_2d(*p, o), std::invalid_argument);
}

TEST(Bake, RegionsAreCropsOfTheWholeBakeBitForBit) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    const int W = 97, H = 61;
    const auto whole = bake(*p, W, H);
    const std::array<int, 4> regions[] = {
        {0, 0, W, H}, {0, 0, 1, 1}, {13, 7, 50, 61}, {96, 60, 97, 61}, {40, 0, 97, 33}};
    for (const auto& rg : regions)
        for (int tile : {5, 64}) {
            BakeOptions o;
            o.width = W;
            o.height = H;
            o.tile_size = tile;
            o.region = rg;
            const auto part = bake_2d(*p, o);
            ASSERT_EQ(part.size(), whole.size());
            for (size_t k = 0; k < part.size(); ++k) {
                const Image& a = part[k].image;
                const Image& b = whole[k].image;
                ASSERT_EQ(a.width(), rg[2] - rg[0]);
                ASSERT_EQ(a.height(), rg[3] - rg[1]);
                for (int y = 0; y < a.height(); ++y)
                    ASSERT_EQ(0, std::memcmp(a.pixel(0, y), b.pixel(rg[0], rg[1] + y),
                                             sizeof(float) * static_cast<size_t>(a.width() * a.channels())))
                        << "row " << y << " of region " << rg[0] << "," << rg[1];
            }
        }
}

TEST(Bake, RejectsRegionsOutsideTheImage) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    for (const std::array<int, 4>& rg : {std::array<int, 4>{-1, 0, 4, 4}, std::array<int, 4>{0, 0, 9, 4},
                                         std::array<int, 4>{3, 3, 3, 4}, std::array<int, 4>{5, 0, 4, 4}}) {
        BakeOptions o;
        o.width = 8;
        o.height = 8;
        o.region = rg;
        EXPECT_THROW(bake_2d(*p, o), std::invalid_argument);
    }
}

TEST(Bake, NonFinitePixelsOfARegionAreReportedInTheWholeGrid) {
    // Infinite exactly where u > 0.5: x = 12 is the first such column of a 24-wide grid.
    auto p = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "p": {"type": "position"}, "u": {"type": "split", "input": "p", "channel": "r"},
        "t": {"type": "threshold", "input": "u", "threshold": 0.5},
        "huge": {"type": "multiply", "a": "t", "b": 3e38}, "inf": {"type": "multiply", "a": "huge", "b": 10}},
        "outputs": {"o": "inf"}})");
    ASSERT_TRUE(p);
    BakeOptions o;
    o.width = 24;
    o.height = 8;
    o.region = {4, 2, 20, 8};
    const auto images = bake_2d(*p, o);
    const auto bad = find_non_finite(*p, images, &o);
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->x, 12);
    EXPECT_EQ(bad->y, 2);
    EXPECT_FALSE(bad->nan);
}

TEST(Bake3D, VoxelsAreTheGraphAtTheirCentresInTheBounds) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = 7;
    o.height = 5;
    o.depth = 3;
    o.bounds = {-1, 0, 2, 1, 0.5, 5};
    o.outputs = {"height"};
    std::vector<BakedVolume> v;
    bake_3d(*p, o, v);
    ASSERT_EQ(v.size(), 1u);
    EvalContext ctx(*p);
    alignas(64) float x[16], y[16], z[16];
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 7; ++i) {
                std::fill_n(x, 16, float(-1 + (i + 0.5) / 7 * 2));
                std::fill_n(y, 16, float(0 + (j + 0.5) / 5 * 0.5));
                std::fill_n(z, 16, float(2 + (k + 0.5) / 3 * 3));
                const Value val = ctx.input(p->outputs()[1].source, ctx.block(x, y, z, 16));
                ASSERT_NEAR(v[0].volume.voxel(i, j, k)[0], val.plane(0)[0], 1e-5)
                    << i << " " << j << " " << k;
            }
}

TEST(Bake3D, BitIdenticalForAnyThreadCountAndBlockSize) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = 37;
    o.height = 21;
    o.depth = 9;
    EXPECT_EQ(expect_volume_bits_across_threads(*p, o, 48), 2u);
}

TEST(Bake3D, TheZeroSliceOfTheUnitBoxIsThe2DBakeOfThatSlice) {
    // A 2D bake is the z = 0 slice; a volume's first slice sits at z = 0.5 / D. Baking a
    // volume over bounds whose first voxel centre is at z = 0 gives the 2D image.
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = o.height = 32;
    o.depth = 1;
    o.bounds = {0, 0, -0.5, 1, 1, 0.5};
    std::vector<BakedVolume> v;
    bake_3d(*p, o, v);
    const auto img = bake(*p, 32, 32);
    for (size_t k = 0; k < img.size(); ++k)
        for (size_t i = 0; i < img[k].image.size(); ++i)
            ASSERT_NEAR(v[k].volume.data()[i], img[k].image.data()[i], 1e-5);
}

TEST(Bake3D, SlabsGiveTheSameBitsAsAOnePieceBake) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = 19;
    o.height = 13;
    o.depth = 11;
    o.bounds = {-0.3, 0.1, 0.2, 1.7, 0.9, 0.6};
    std::vector<BakedVolume> whole;
    bake_3d(*p, o, whole);
    for (int slab : {1, 3, 4, 11}) {
        SCOPED_TRACE("slab depth " + std::to_string(slab));
        std::vector<BakedVolume> part;
        for (int z0 = 0; z0 < o.depth; z0 += slab) {
            VolumeBakeOptions s = o;
            s.z_begin = z0;
            s.z_end = std::min(o.depth, z0 + slab);
            s.threads = 1 + z0 % 2;
            bake_3d(*p, s, part);
            ASSERT_EQ(part.size(), whole.size());
            for (size_t k = 0; k < part.size(); ++k) {
                const Volume& v = part[k].volume;
                ASSERT_EQ(v.depth(), s.z_end - s.z_begin);
                ASSERT_EQ(std::memcmp(v.data(), whole[k].volume.voxel(0, 0, z0), v.size() * sizeof(float)), 0)
                    << "output " << k << ", slab at z " << z0;
            }
        }
    }
}

TEST(Bake3D, RejectsSlabsOutsideTheDepth) {
    auto p = test::compile_ok(kMarble);
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = o.height = o.depth = 4;
    std::vector<BakedVolume> v;
    for (const auto& [b, e] : {std::pair{-1, 2}, {2, 2}, {3, 5}, {4, -1}}) {
        o.z_begin = b;
        o.z_end = e;
        EXPECT_THROW(bake_3d(*p, o, v), std::invalid_argument) << b << " " << e;
    }
}

}  // namespace
}  // namespace texgraph
