// Simplex noise: the brute-force reference's analytic facts (zeros at lattice points,
// periods, statistics), every SIMD target of the block kernel against it, and the node's
// tiling inside a fractal.

#include "noise/simplex.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "graph/program.hpp"
#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph::noise {
namespace {

using test::for_each_simd_target;
using test::Points;
using test::random_points;

TEST(SimplexReference, IsZeroAtEveryLatticePoint) {
    // Both halves of the body-centred cubic lattice: the own contribution vanishes there and
    // every other point is at least sqrt(3)/2 away, beyond the kernel radius sqrt(1/2).
    for (int x = -3; x < 3; ++x)
        for (int y = -3; y < 3; ++y)
            for (int z = -2; z < 2; ++z) {
                EXPECT_EQ(simplex_reference(4, x, y, z), 0.0);
                EXPECT_EQ(simplex_reference(4, x + 0.5, y + 0.5, z + 0.5), 0.0);
            }
}

TEST(SimplexReference, StatisticsOfTheDistribution) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> d(-500.0, 500.0);
    double sum = 0, sum2 = 0, lo = 0, hi = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double v = simplex_reference(7, d(rng), d(rng), d(rng));
        sum += v;
        sum2 += v * v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    // Independent samples: the standard error of the mean is 0.39 / sqrt(n) < 0.001.
    EXPECT_NEAR(mean, 0.0, 0.005);
    EXPECT_GT(sd, 0.34);
    EXPECT_LT(sd, 0.44);
    EXPECT_GE(lo, -1.0);
    EXPECT_LE(hi, 1.0);
    // ... and the range is used: the extremes come close to +-1.
    EXPECT_GT(hi, 0.85);
    EXPECT_LT(lo, -0.85);
}

TEST(SimplexReference, TheLargestValueIsBelowOne) {
    // One vertex alone, at distance sqrt(1/18) along a gradient of length sqrt(2): the
    // maximum of (1/2 - r^2)^4 sqrt(2) r, scaled.
    const double r = std::sqrt(0.5 / 9.0);
    const double peak = std::pow(0.5 - r * r, 4) * std::sqrt(2.0) * r * kSimplexScale;
    EXPECT_GT(peak, 0.99);
    EXPECT_LT(peak, 1.0);
    // Hill-climb from the largest of many samples: nothing beats 1.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> d(0.0, 40.0);
    double best = 0, bx = 0, by = 0, bz = 0;
    for (int i = 0; i < 100000; ++i) {
        const double x = d(rng), y = d(rng), z = d(rng), v = std::fabs(simplex_reference(2, x, y, z));
        if (v > best) best = v, bx = x, by = y, bz = z;
    }
    double step = 0.05;
    for (int i = 0; i < 4000; ++i) {
        std::uniform_real_distribution<double> s(-step, step);
        const double x = bx + s(rng), y = by + s(rng), z = bz + s(rng),
                     v = std::fabs(simplex_reference(2, x, y, z));
        if (v > best) best = v, bx = x, by = y, bz = z;
        if (i % 500 == 499) step *= 0.5;
    }
    EXPECT_GT(best, 0.95);
    EXPECT_LE(best, 1.0);
}

TEST(SimplexReference, PeriodicNoiseRepeatsWithItsPeriod) {
    for (const std::array<int, 3> period :
         {std::array<int, 3>{5, 7, 3}, std::array<int, 3>{1, 1, 1}, std::array<int, 3>{4, 9, 2}}) {
        std::mt19937 rng(2);
        std::uniform_real_distribution<double> d(-20.0, 20.0);
        for (int i = 0; i < 500; ++i) {
            const double x = d(rng), y = d(rng), z = d(rng);
            const double v = simplex_reference(3, x, y, z, period);
            EXPECT_NEAR(simplex_reference(3, x + period[0], y, z, period), v, 1e-9);
            EXPECT_NEAR(simplex_reference(3, x, y - period[1], z, period), v, 1e-9);
            EXPECT_NEAR(simplex_reference(3, x, y, z + 2 * period[2], period), v, 1e-9);
        }
    }
    // ... and not with a shorter shift, nor without the period.
    const std::array<int, 3> period{5, 7, 3};
    double shorter = 0, unwrapped = 0;
    for (int i = 0; i < 50; ++i) {
        const double x = 0.31 * i, y = 0.17 * i, z = 0.05 * i;
        shorter +=
            std::fabs(simplex_reference(3, x, y, z, period) - simplex_reference(3, x + 1, y, z, period));
        unwrapped += std::fabs(simplex_reference(3, x, y, z) - simplex_reference(3, x + 5, y, z));
    }
    EXPECT_GT(shorter, 1.0);
    EXPECT_GT(unwrapped, 1.0);
}

TEST(SimplexReference, SeedsMatter) {
    int differ = 0;
    for (int i = 0; i < 100; ++i) {
        const double x = 0.37 * i, y = 0.21 * i, z = 0.13 * i;
        differ += simplex_reference(1, x, y, z) != simplex_reference(2, x, y, z);
    }
    EXPECT_GT(differ, 90);
}

// The reference gets the kernel's lattice coordinates exactly: frequencies that are powers of
// two and no offset make frequency * p exact in float, with or without an FMA. (Elsewhere
// the kernel's multiply-add may round differently from the test's, by an ulp of the lattice
// coordinate; the next test covers offsets near the origin where that ulp is small.)
TEST(SimplexBlock, EveryTargetMatchesTheReference) {
    const size_t n = 4096;
    const Points pts = random_points(n, -30.0f, 30.0f, 4);
    for (uint32_t seed : {0u, 9u}) {
        for (const std::array<int, 3> period :
             {std::array<int, 3>{0, 0, 0}, std::array<int, 3>{4, 6, 3}, std::array<int, 3>{1, 2, 1}}) {
            LatticeParams prm;
            prm.frequency = {2.0f, 0.5f, 1.0f};
            prm.period = period;
            prm.seed = seed;
            for_each_simd_target([&] {
                std::vector<float> out(n);
                simplex_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
                double worst = 0;
                for (size_t i = 0; i < n; ++i) {
                    const double ref =
                        simplex_reference(seed, 2.0 * pts.x[i], 0.5 * pts.y[i], pts.z[i], period);
                    worst = std::max(worst, std::fabs(ref - out[i]));
                }
                EXPECT_LT(worst, 1e-5) << "seed " << seed << " period " << period[0];
            });
        }
    }
}

TEST(SimplexBlock, EveryTargetMatchesTheReferenceWithOffsets) {
    const size_t n = 4096;
    const Points pts = random_points(n, -1.0f, 1.0f, 7);
    LatticeParams prm;
    prm.frequency = {1.7f, 0.9f, 1.3f};
    prm.offset = {0.25f, -0.75f, 1.5f};
    prm.period = {3, 0, 5};
    prm.seed = 5;
    for_each_simd_target([&] {
        std::vector<float> out(n);
        simplex_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
        double worst = 0;
        for (size_t i = 0; i < n; ++i) {
            const double ref =
                simplex_reference(5, double(prm.frequency[0]) * pts.x[i] + prm.offset[0],
                                  double(prm.frequency[1]) * pts.y[i] + prm.offset[1],
                                  double(prm.frequency[2]) * pts.z[i] + prm.offset[2], prm.period);
            worst = std::max(worst, std::fabs(ref - out[i]));
        }
        EXPECT_LT(worst, 1e-5);
    });
}

TEST(SimplexBlock, ScaleMultipliesTheCoordinates) {
    const size_t n = 256;
    const Points pts = random_points(n, -3.0f, 3.0f, 8);
    LatticeParams prm;
    prm.frequency = {2.0f, 2.0f, 2.0f};
    prm.seed = 3;
    std::vector<float> out(n);
    simplex_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data(), 4.0f);
    for (size_t i = 0; i < n; ++i)
        EXPECT_NEAR(out[i], simplex_reference(3, 8.0 * pts.x[i], 8.0 * pts.y[i], 8.0 * pts.z[i]), 1e-5);
}

TEST(SimplexBlock, PlanarPathEqualsTheVolumeSliceOnEveryTarget) {
    const size_t n = 2048;
    const Points pts = random_points(n, 0.0f, 1.0f, 5);
    for (float z : {0.0f, 0.37f}) {
        const std::vector<float> zs(n, z);
        LatticeParams prm;
        prm.frequency = {8.0f, 8.0f, 8.0f};
        prm.period = {8, 8, 8};
        for_each_simd_target([&] {
            std::vector<float> planar(n), volume(n);
            simplex_block_planar(prm, pts.x.data(), pts.y.data(), z, n, planar.data());
            simplex_block(prm, pts.x.data(), pts.y.data(), zs.data(), n, volume.data());
            EXPECT_EQ(std::memcmp(planar.data(), volume.data(), n * sizeof(float)), 0);
        });
    }
}

TEST(SimplexBlock, ResultOfAPointDoesNotDependOnItsPositionInTheBlock) {
    const size_t n = 256;
    const Points pts = random_points(n, -10.0f, 10.0f, 6);
    LatticeParams prm;
    prm.seed = 1;
    for_each_simd_target([&] {
        std::vector<float> out(n), shifted(n + 16);
        simplex_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
        std::vector<float> x(16, 0.5f), y(16, 0.5f), z(16, 0.5f);
        x.insert(x.end(), pts.x.begin(), pts.x.end());
        y.insert(y.end(), pts.y.begin(), pts.y.end());
        z.insert(z.end(), pts.z.begin(), pts.z.end());
        simplex_block(prm, x.data(), y.data(), z.data(), n + 16, shifted.data());
        EXPECT_EQ(std::memcmp(out.data(), shifted.data() + 16, n * sizeof(float)), 0);
    });
}

TEST(SimplexBlock, AnyInputGivesFiniteValues) {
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
        simplex_block(prm, x.data(), y.data(), z.data(), x.size(), out.data());
        for (float v : out) EXPECT_TRUE(std::isfinite(v) && std::fabs(v) <= 1.0f) << v;
    });
}

// Through the graph: an fBm of simplex noise in a tileable graph tiles at every octave
// (each octave sees its own domain period, lacunarity^i).
TEST(SimplexNode, FractalOfSimplexTiles) {
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "n": {"type": "simplex", "frequency": [3, 5, 2], "seed": 4},
        "f": {"type": "fbm", "input": "n", "octaves": 5, "lacunarity": 3}},
        "outputs": {"out": "f"}})");
    ASSERT_TRUE(p);
    constexpr size_t n = 64;
    alignas(64) float x[3][n], y[3][n], z[n] = {};
    for (size_t i = 0; i < n; ++i) {
        x[0][i] = 0.011f + 0.0155f * i;
        y[0][i] = 0.973f - 0.0147f * i;
        x[1][i] = x[0][i] - 1.0f;
        y[1][i] = y[0][i];
        x[2][i] = x[0][i];
        y[2][i] = y[0][i] + 1.0f;
    }
    EvalContext ctx(*p);
    std::vector<Value> v;
    for (int k = 0; k < 3; ++k) {
        Block b = ctx.block(x[k], y[k], z, n);
        b.z_const = true;
        v.push_back(ctx.input(p->outputs()[0].source, b));
    }
    for (size_t i = 0; i < n; ++i) {
        EXPECT_NEAR(v[0].plane(0)[i], v[1].plane(0)[i], 1e-3) << i;
        EXPECT_NEAR(v[0].plane(0)[i], v[2].plane(0)[i], 1e-3) << i;
    }
}

TEST(SimplexNode, TileableGraphRoundsTheFrequencyWithAWarning) {
    const Diagnostics d = test::compile_diags(R"({"texgraph": 1, "nodes": {
        "n": {"type": "simplex", "frequency": 4.5}}, "outputs": {"out": "n"}})");
    ASSERT_FALSE(d.has_errors()) << d.format();
    ASSERT_EQ(d.items().size(), 1u) << d.format();
    EXPECT_EQ(d.items()[0].severity, Severity::Warning);
    EXPECT_EQ(d.items()[0].field, "frequency");
    EXPECT_NE(d.items()[0].message.find("rounded to 5"), std::string::npos) << d.items()[0].message;
    const Diagnostics quiet = test::compile_diags(R"({"texgraph": 1, "tileable": false, "nodes": {
        "n": {"type": "simplex", "frequency": 4.5}}, "outputs": {"out": "n"}})");
    EXPECT_TRUE(quiet.items().empty()) << quiet.format();
}

// --- 2D ---------------------------------------------------------------------------------

TEST(Simplex2Reference, IsZeroAtEveryLatticePoint) {
    for (int i = -3; i < 3; ++i)
        for (int j = -3; j < 3; ++j) EXPECT_EQ(simplex2_reference(4, i - 0.5 * j, j), 0.0) << i << " " << j;
}

TEST(Simplex2Reference, StatisticsOfTheDistribution) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> d(-500.0, 500.0);
    double sum = 0, sum2 = 0, lo = 0, hi = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double v = simplex2_reference(7, d(rng), d(rng));
        sum += v;
        sum2 += v * v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.006);  // standard error 0.48 / sqrt(n) < 0.0011
    EXPECT_GT(sd, 0.42);
    EXPECT_LT(sd, 0.53);
    EXPECT_GE(lo, -1.0);
    EXPECT_LE(hi, 1.0);
    EXPECT_GT(hi, 0.9);
    EXPECT_LT(lo, -0.9);
}

TEST(Simplex2Reference, RepeatsWithAnIntegerPeriodInXAndAnEvenOneInY) {
    for (const std::array<int, 2> period :
         {std::array<int, 2>{3, 4}, std::array<int, 2>{1, 2}, std::array<int, 2>{7, 10}}) {
        std::mt19937 rng(2);
        std::uniform_real_distribution<double> d(-20.0, 20.0);
        for (int i = 0; i < 500; ++i) {
            const double x = d(rng), y = d(rng);
            const double v = simplex2_reference(3, x, y, period);
            EXPECT_NEAR(simplex2_reference(3, x + period[0], y, period), v, 1e-9);
            EXPECT_NEAR(simplex2_reference(3, x, y - period[1], period), v, 1e-9);
        }
    }
    // Half an even period in y moves the rows by half a cell: a different lattice position.
    double moved = 0;
    for (int i = 0; i < 50; ++i) {
        const double x = 0.31 * i, y = 0.17 * i;
        moved += std::fabs(simplex2_reference(3, x, y, {3, 4}) - simplex2_reference(3, x, y + 2, {3, 4}));
    }
    EXPECT_GT(moved, 1.0);
}

TEST(Simplex2Block, EveryTargetMatchesTheReference) {
    const size_t n = 4096;
    const Points pts = random_points(n, -30.0f, 30.0f, 4);
    for (const std::array<int, 3> period :
         {std::array<int, 3>{0, 0, 0}, std::array<int, 3>{5, 6, 0}, std::array<int, 3>{1, 2, 0}}) {
        LatticeParams prm;
        prm.frequency = {2.0f, 0.5f, 1.0f};
        prm.period = period;
        prm.seed = 9;
        for_each_simd_target([&] {
            std::vector<float> out(n);
            simplex2_block(prm, pts.x.data(), pts.y.data(), n, out.data());
            double worst = 0;
            for (size_t i = 0; i < n; ++i)
                worst = std::max(worst, std::fabs(simplex2_reference(9, 2.0 * pts.x[i], 0.5 * pts.y[i],
                                                                     {period[0], period[1]}) -
                                                  out[i]));
            EXPECT_LT(worst, 1e-5) << "period " << period[0];
        });
    }
}

TEST(SimplexNode, TwoDimensionalFormTilesWithItsRowsRoundedToEven) {
    const Diagnostics d = test::compile_diags(R"({"texgraph": 1, "nodes": {
        "n": {"type": "simplex", "frequency": [3, 5, 1], "dimensions": "2d"}}, "outputs": {"out": "n"}})");
    ASSERT_FALSE(d.has_errors()) << d.format();
    ASSERT_EQ(d.items().size(), 1u) << d.format();
    EXPECT_NE(d.items()[0].message.find("[3, 6, 1]"), std::string::npos) << d.items()[0].message;
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "n": {"type": "simplex", "frequency": [3, 6, 1], "dimensions": "2d", "seed": 2},
        "f": {"type": "fbm", "input": "n", "octaves": 4, "lacunarity": 3}},
        "outputs": {"out": "f"}})");
    ASSERT_TRUE(p);
    constexpr size_t n = 64;
    alignas(64) float x[2][n], y[2][n], z[n] = {};
    for (size_t i = 0; i < n; ++i) {
        x[0][i] = 0.011f + 0.0155f * i;
        y[0][i] = 0.973f - 0.0147f * i;
        x[1][i] = x[0][i] + 1.0f;
        y[1][i] = y[0][i] - 1.0f;
    }
    EvalContext ctx(*p);
    Block b0 = ctx.block(x[0], y[0], z, n), b1 = ctx.block(x[1], y[1], z, n);
    b0.z_const = b1.z_const = true;
    const Value v0 = ctx.input(p->outputs()[0].source, b0), v1 = ctx.input(p->outputs()[0].source, b1);
    for (size_t i = 0; i < n; ++i) EXPECT_NEAR(v0.plane(0)[i], v1.plane(0)[i], 1e-3) << i;
}

}  // namespace
}  // namespace texgraph::noise
