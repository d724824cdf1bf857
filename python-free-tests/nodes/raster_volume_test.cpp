// Raster nodes in 3D bakes (volumes): dilate, erode and distance_transform against 3D
// brute-force references (balls and Euclidean distances over the voxels, wrapping in a
// tileable graph over the unit box), the histogram nodes over the whole volume, and every one
// of them baked slab by slab bit-identical to the one-slab bake.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

constexpr int N = 16;

std::string volume_graph(const std::string& type, const std::string& fields, bool tileable) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") + R"(, "nodes": {
  "src": {"type": "perlin", "frequency": 3, "seed": 9},
  "r": {"type": ")" +
           type + R"(", "input": "src")" + fields + R"(}}, "outputs": {"out": "r"}})";
}

std::vector<float> bake_volume(const Program& p, int z_begin = 0, int z_end = -1, int threads = 2) {
    VolumeBakeOptions o;
    o.width = o.height = o.depth = N;
    o.threads = threads;
    o.z_begin = z_begin;
    o.z_end = z_end;
    std::vector<BakedVolume> v;
    bake_3d(p, o, v);
    return std::vector<float>(v[0].volume.data(), v[0].volume.data() + v[0].volume.size());
}

std::vector<float> source(bool tileable) {
    auto p = test::compile_ok(std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
                              R"(, "nodes": {"src": {"type": "perlin", "frequency": 3, "seed": 9}},
                              "outputs": {"out": "src"}})");
    return bake_volume(*p);
}

int at(int i, bool wrap) { return wrap ? ((i % N) + N) % N : std::clamp(i, 0, N - 1); }
size_t index(int i, int j, int k) { return (static_cast<size_t>(k) * N + j) * N + i; }

/// Slabs of 5 slices (the last one shorter), against the whole bake.
void expect_slabs_identical(const Program& p) {
    const std::vector<float> whole = bake_volume(p);
    for (int z0 = 0; z0 < N; z0 += 5) {
        const int z1 = std::min(N, z0 + 5);
        const std::vector<float> slab = bake_volume(p, z0, z1, 3);
        ASSERT_EQ(slab.size(), static_cast<size_t>(N) * N * (z1 - z0));
        EXPECT_TRUE(
            std::equal(slab.begin(), slab.end(), whole.begin() + static_cast<ptrdiff_t>(index(0, 0, z0))))
            << "slab at " << z0;
    }
}

TEST(RasterVolume, DilateAndErodeAreBallsIn3DAndSlabsAreIdentical) {
    // 0.14 of the box: 2.24 voxels, no voxel exactly on the ball's surface.
    const double r = 0.14 * N;
    for (const bool wrap : {true, false})
        for (const bool dilate : {true, false}) {
            SCOPED_TRACE(std::string(dilate ? "dilate" : "erode") + (wrap ? ", tileable" : ""));
            auto p = test::compile_ok(volume_graph(dilate ? "dilate" : "erode", R"(, "radius": 0.14)", wrap));
            ASSERT_TRUE(p);
            const std::vector<float> in = source(wrap), got = bake_volume(*p);
            const int reach = static_cast<int>(std::floor(r));
            int wrong = 0;
            for (int k = 0; k < N; ++k)
                for (int j = 0; j < N; ++j)
                    for (int i = 0; i < N; ++i) {
                        float best = dilate ? -std::numeric_limits<float>::infinity()
                                            : std::numeric_limits<float>::infinity();
                        for (int dz = -reach; dz <= reach; ++dz)
                            for (int dy = -reach; dy <= reach; ++dy)
                                for (int dx = -reach; dx <= reach; ++dx) {
                                    if (dx * dx + dy * dy + dz * dz > r * r) continue;
                                    const float v =
                                        in[index(at(i + dx, wrap), at(j + dy, wrap), at(k + dz, wrap))];
                                    best = dilate ? std::max(best, v) : std::min(best, v);
                                }
                        wrong += got[index(i, j, k)] != best;
                    }
            EXPECT_EQ(wrong, 0);
            expect_slabs_identical(*p);
        }
}

TEST(RasterVolume, DistanceTransformIsEuclideanIn3DAndSlabsAreIdentical) {
    for (const bool wrap : {true, false}) {
        SCOPED_TRACE(wrap ? "tileable" : "not tileable");
        auto p = test::compile_ok(
            volume_graph("distance_transform", R"(, "threshold": 0.25, "signed": true)", wrap));
        ASSERT_TRUE(p);
        const std::vector<float> in = source(wrap), got = bake_volume(*p);
        std::vector<std::array<int, 3>> set, clear;
        for (int k = 0; k < N; ++k)
            for (int j = 0; j < N; ++j)
                for (int i = 0; i < N; ++i) (in[index(i, j, k)] > 0.25f ? set : clear).push_back({i, j, k});
        ASSERT_FALSE(set.empty());
        ASSERT_FALSE(clear.empty());
        auto nearest = [&](int i, int j, int k, const std::vector<std::array<int, 3>>& to) {
            double best = 1e300;
            for (const auto& q : to) {
                double s = 0;
                const int c[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) {
                    int d = std::abs(c[a] - q[static_cast<size_t>(a)]);
                    if (wrap) d = std::min(d, N - d);
                    s += static_cast<double>(d) * d;
                }
                best = std::min(best, s);
            }
            return std::sqrt(best) / N;  // voxels of 1/N of the unit box
        };
        double worst = 0;
        for (int k = 0; k < N; ++k)
            for (int j = 0; j < N; ++j)
                for (int i = 0; i < N; ++i) {
                    const bool inside = in[index(i, j, k)] > 0.25f;
                    const double want = inside ? -nearest(i, j, k, clear) : nearest(i, j, k, set);
                    worst = std::max(worst, std::fabs(got[index(i, j, k)] - want));
                }
        EXPECT_LT(worst, 1e-6);
        expect_slabs_identical(*p);
    }
}

TEST(RasterVolume, HistogramNodesSeeTheWholeVolumeAndSlabsAreIdentical) {
    const std::vector<float> in = source(false);
    const auto [lo, hi] = std::minmax_element(in.begin(), in.end());
    {
        // auto_levels stretches the whole volume's range, not a slab's.
        auto p = test::compile_ok(volume_graph("auto_levels", "", false));
        ASSERT_TRUE(p);
        const std::vector<float> got = bake_volume(*p);
        double worst = 0;
        for (size_t i = 0; i < in.size(); ++i)
            worst = std::max(worst, static_cast<double>(std::fabs(got[i] - (in[i] - *lo) / (*hi - *lo))));
        EXPECT_LT(worst, 1e-6);
        EXPECT_EQ(*std::min_element(got.begin(), got.end()), 0.0f);
        EXPECT_EQ(*std::max_element(got.begin(), got.end()), 1.0f);
        expect_slabs_identical(*p);
    }
    {
        // histogram_scan at position 0.3 with a hard step: 30% of the voxels come out white.
        auto p =
            test::compile_ok(volume_graph("histogram_scan", R"(, "position": 0.3, "contrast": 1)", false));
        ASSERT_TRUE(p);
        const std::vector<float> got = bake_volume(*p);
        const double white = std::count(got.begin(), got.end(), 1.0f) / static_cast<double>(got.size());
        EXPECT_NEAR(white, 0.3, 2.0 / got.size() + 1e-9);
        expect_slabs_identical(*p);
    }
    {
        auto p =
            test::compile_ok(volume_graph("histogram_range", R"(, "range": 0.4, "position": 0.6)", true));
        ASSERT_TRUE(p);
        const std::vector<float> got = bake_volume(*p);
        EXPECT_FLOAT_EQ(*std::min_element(got.begin(), got.end()), 0.4f);
        EXPECT_FLOAT_EQ(*std::max_element(got.begin(), got.end()), 0.8f);
        expect_slabs_identical(*p);
    }
}

}  // namespace
}  // namespace texgraph
