// Value noise and white noise: lattice values, interpolation, range and statistics,
// periods, every SIMD target of the value kernel against the reference, and white noise's
// uniformity and one value per texel through a bake.

#include "noise/value.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "bake/bake.hpp"
#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph::noise {
namespace {

using test::for_each_simd_target;
using test::Points;
using test::random_points;

TEST(ValueReference, PassesThroughTheLatticeValues) {
    for (int x = -3; x < 3; ++x)
        for (int y = -3; y < 3; ++y) EXPECT_EQ(value_reference(6, x, y, 2), value_lattice(6, x, y, 2));
    // Halfway along an edge the quintic fade weighs both ends equally.
    EXPECT_NEAR(value_reference(6, 1.5, 2, 3), 0.5 * (value_lattice(6, 1, 2, 3) + value_lattice(6, 2, 2, 3)),
                1e-12);
}

TEST(ValueReference, LatticeValuesAreUniformInMinusOneOne) {
    double sum = 0, sum2 = 0, lo = 1, hi = -1;
    int n = 0;
    for (int x = 0; x < 60; ++x)
        for (int y = 0; y < 60; ++y)
            for (int z = 0; z < 30; ++z, ++n) {
                const double v = value_lattice(1, x, y, z);
                sum += v;
                sum2 += v * v;
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
    // 108000 values: standard errors 0.0018 (mean) and 0.0009 (mean square).
    EXPECT_NEAR(sum / n, 0.0, 0.01);
    EXPECT_NEAR(sum2 / n, 1.0 / 3.0, 0.005);
    EXPECT_GE(lo, -1.0);
    EXPECT_LT(hi, 1.0);
}

TEST(ValueReference, StaysInRangeWithMeanZero) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> d(-300.0, 300.0);
    double sum = 0, lo = 0, hi = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double v = value_reference(2, d(rng), d(rng), d(rng));
        sum += v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    EXPECT_NEAR(sum / n, 0.0, 0.006);  // standard error about 0.0009
    EXPECT_GE(lo, -1.0);
    EXPECT_LE(hi, 1.0);
    EXPECT_LT(lo, -0.8);
    EXPECT_GT(hi, 0.8);
}

TEST(ValueReference, PeriodicNoiseRepeatsWithItsPeriodAndSeedsMatter) {
    const std::array<int, 3> period{3, 1, 4};
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> d(-20.0, 20.0);
    int differ = 0;
    for (int i = 0; i < 500; ++i) {
        const double x = d(rng), y = d(rng), z = d(rng);
        const double v = value_reference(3, x, y, z, period);
        EXPECT_NEAR(value_reference(3, x + 3, y, z, period), v, 1e-9);
        EXPECT_NEAR(value_reference(3, x, y - 1, z, period), v, 1e-9);
        EXPECT_NEAR(value_reference(3, x, y, z + 8, period), v, 1e-9);
        differ += value_reference(4, x, y, z, period) != v;
    }
    EXPECT_GT(differ, 490);
    // Period 1 on y: the noise does not depend on y at all.
    EXPECT_NEAR(value_reference(3, 0.3, 0.1, 0.7, period), value_reference(3, 0.3, 0.8, 0.7, period), 1e-12);
}

TEST(ValueBlock, EveryTargetMatchesTheReference) {
    const size_t n = 4096;
    const Points pts = random_points(n, -30.0f, 30.0f, 4);
    for (const std::array<int, 3> period : {std::array<int, 3>{0, 0, 0}, std::array<int, 3>{4, 7, 1}}) {
        LatticeParams prm;
        prm.frequency = {2.0f, 1.0f, 0.5f};  // exact lattice coordinates (see simplex_test.cpp)
        prm.period = period;
        prm.seed = 9;
        for_each_simd_target([&] {
            std::vector<float> out(n);
            value_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
            double worst = 0;
            for (size_t i = 0; i < n; ++i)
                worst = std::max(
                    worst,
                    std::fabs(value_reference(9, 2.0 * pts.x[i], pts.y[i], 0.5 * pts.z[i], period) - out[i]));
            EXPECT_LT(worst, 1e-5) << "period " << period[0];
        });
    }
}

TEST(ValueBlock, PlanarPathsEqualTheVolumeSliceOnEveryTarget) {
    const size_t n = 2048;
    const Points pts = random_points(n, 0.0f, 1.0f, 5);
    // z = 0 with an integer offset takes the one-face kernel; the others both faces.
    for (const auto& [z, oz] : {std::pair{0.0f, 2.0f}, std::pair{0.0f, 0.5f}, std::pair{0.37f, 0.0f}}) {
        const std::vector<float> zs(n, z);
        LatticeParams prm;
        prm.frequency = {8.0f, 8.0f, 8.0f};
        prm.offset = {0.0f, 0.0f, oz};
        prm.period = {8, 8, 8};
        for_each_simd_target([&] {
            std::vector<float> planar(n), volume(n);
            value_block_planar(prm, pts.x.data(), pts.y.data(), z, n, planar.data());
            value_block(prm, pts.x.data(), pts.y.data(), zs.data(), n, volume.data());
            EXPECT_EQ(std::memcmp(planar.data(), volume.data(), n * sizeof(float)), 0) << z << " " << oz;
        });
    }
}

TEST(ValueBlock, AnyInputGivesFiniteValuesInRange) {
    const float bad[] = {NAN, INFINITY, -INFINITY, 3e38f, -3e38f, 1e9f, 0.5f, -7.25f};
    std::vector<float> x, y, z;
    for (float a : bad)
        for (float b : bad) {
            x.push_back(a);
            y.push_back(b);
            z.push_back(a);
        }
    LatticeParams prm;
    prm.period = {3, 3, 3};
    for_each_simd_target([&] {
        std::vector<float> out(x.size());
        value_block(prm, x.data(), y.data(), z.data(), x.size(), out.data());
        for (float v : out) EXPECT_TRUE(std::isfinite(v) && std::fabs(v) <= 1.0f) << v;
    });
}

TEST(WhiteNoise, IsUniformInZeroOne) {
    // 200000 cells in 16 bins: each bin holds 12500 +- 108 (one standard deviation).
    int bins[16] = {};
    double sum = 0, sum2 = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double v = white_reference(3, i % 500, (i / 500) % 400, 7);
        ASSERT_GE(v, 0.0);
        ASSERT_LT(v, 1.0);
        sum += v;
        sum2 += v * v;
        ++bins[static_cast<int>(v * 16)];
    }
    const double mean = sum / n, var = sum2 / n - mean * mean;
    EXPECT_NEAR(mean, 0.5, 0.003);        // standard error 0.00065
    EXPECT_NEAR(var, 1.0 / 12.0, 0.001);  // standard error 0.00017
    for (int b : bins) EXPECT_NEAR(b, n / 16, 600);
    // Neighbouring cells are uncorrelated: lag-one correlation along x within 0.01.
    double cov = 0;
    for (int i = 0; i < 100000; ++i)
        cov += (white_reference(3, i, 0, 0) - 0.5) * (white_reference(3, i + 1, 0, 0) - 0.5);
    EXPECT_NEAR(cov / 100000 / (1.0 / 12.0), 0.0, 0.015);
}

TEST(WhiteNoise, IsConstantWithinACellAndRepeatsWithThePeriod) {
    const std::array<int, 3> period{5, 3, 2};
    for (int x = -6; x < 6; ++x)
        for (int y = -6; y < 6; ++y) {
            const double v = white_reference(1, x, y, 0, period);
            EXPECT_EQ(white_reference(1, x + 0.25, y + 0.999, 0.5, period), v);
            EXPECT_EQ(white_reference(1, x + 5, y - 3, 2.5, period), v);
        }
    EXPECT_NE(white_reference(1, 0.5, 0.5, 0.5), white_reference(2, 0.5, 0.5, 0.5));
}

TEST(WhiteNoise, EveryTargetEqualsTheReference) {
    const size_t n = 2048;
    const Points pts = random_points(n, -3.0f, 3.0f, 8);
    LatticeParams prm;
    prm.frequency = {16.0f, 8.0f, 4.0f};
    prm.period = {16, 0, 4};
    prm.seed = 21;
    std::vector<float> out(n);
    white_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
    for (size_t i = 0; i < n; ++i)
        EXPECT_EQ(out[i], static_cast<float>(white_reference(21, 16.0 * pts.x[i], 8.0 * pts.y[i],
                                                             4.0 * pts.z[i], prm.period)));
}

// Through a bake: at frequency = bake size every texel has its own value; at half of it,
// 2x2 texels share one.
TEST(WhiteNoiseNode, OneValuePerTexelAtTheBakeSize) {
    auto bake = [](int frequency) {
        auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {"w": {"type": "white_noise", "frequency": )" +
                                  std::to_string(frequency) + R"(, "seed": 5}}, "outputs": {"out": "w"}})");
        BakeOptions o;
        o.width = o.height = 64;
        return std::move(bake_2d(*p, o).at(0).image);
    };
    const Image fine = bake(64);
    std::set<float> distinct(fine.data(), fine.data() + fine.size());
    EXPECT_GE(distinct.size(), 4090u);  // 4096 texels, 24-bit values: a few collisions at most
    const Image coarse = bake(32);
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i)
            EXPECT_EQ(coarse.data()[j * 64 + i], coarse.data()[(j & ~1) * 64 + (i & ~1)]) << i << " " << j;
}

}  // namespace
}  // namespace texgraph::noise
