// Fractal sums against their formulas and statistics.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nodes/lattice.hpp"
#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

using test::eval_points;

using Cloud = test::Points;

/// Improved noise of seed 0 at octave scale `scale` of frequency f, as the perlin node
/// evaluates it: the lattice of each octave shifted by lattice_shift (x and y).
double octave_noise(double f, double scale, float x, float y, float z) {
    const auto s = lattice_shift(0, {scale, scale, scale});
    return noise::improved_noise(f * (scale * x) + s[0], f * (scale * y) + s[1], f * (scale * z));
}

/// n points uniform in [0, extent)^3.
Cloud random_cloud(size_t n, float extent, uint32_t seed) {
    return test::random_points(n, 0.0f, extent, seed);
}

std::string fractal_graph(const std::string& type, const std::string& fields, bool tileable = false) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") + R"(, "nodes": {
        "n": {"type": "perlin", "frequency": 3.3, "seed": 0},
        "f": {"type": ")" +
           type + R"(", "input": "n")" + fields + R"(}},
        "outputs": {"out": "f"}})";
}

TEST(Turbulence, EqualsPerlinsSumOfAbsoluteOctaves) {
    auto p = test::compile_ok(fractal_graph("turbulence", R"(, "octaves": 5, "lacunarity": 2, "gain": 0.5)"));
    ASSERT_TRUE(p);
    const Cloud c = random_cloud(1024, 4.0f, 1);
    const auto v = eval_points(*p, c.x, c.y, c.z);
    for (size_t i = 0; i < v.size(); ++i) {
        double expect = 0, amp = 1, scale = 1;
        for (int o = 0; o < 5; ++o) {
            const double f = 3.3f;  // the node's frequency, as float
            expect += amp * std::fabs(octave_noise(f, scale, c.x[i], c.y[i], c.z[i]));
            amp *= 0.5;
            scale *= 2;
        }
        ASSERT_NEAR(v[i], expect, 2e-5) << i;
    }
}

TEST(Fbm, OneOctaveIsTheInput) {
    auto one = test::compile_ok(fractal_graph("fbm", R"(, "octaves": 1)"));
    auto raw = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "n": {"type": "perlin", "frequency": 3.3}}, "outputs": {"out": "n"}})");
    ASSERT_TRUE(one && raw);
    const Cloud c = random_cloud(512, 3.0f, 2);
    EXPECT_EQ(eval_points(*one, c.x, c.y, c.z), eval_points(*raw, c.x, c.y, c.z));
}

TEST(Fbm, VarianceFollowsTheGeometricSeries) {
    // Octaves of lacunarity 2 are nearly uncorrelated, so var(fbm) ~ var(noise) * sum gain^2i.
    auto fbm = test::compile_ok(fractal_graph("fbm", R"(, "octaves": 6, "gain": 0.5)"));
    auto raw = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "n": {"type": "perlin", "frequency": 3.3}}, "outputs": {"out": "n"}})");
    ASSERT_TRUE(fbm && raw);
    const Cloud c = random_cloud(65536, 60.0f, 3);
    auto variance = [](const std::vector<float>& v) {
        double s = 0, s2 = 0;
        for (float x : v) {
            s += x;
            s2 += double(x) * x;
        }
        const double m = s / v.size();
        return s2 / v.size() - m * m;
    };
    const double vn = variance(eval_points(*raw, c.x, c.y, c.z));
    const double vf = variance(eval_points(*fbm, c.x, c.y, c.z));
    double series = 0;
    for (int i = 0; i < 6; ++i) series += std::pow(0.25, i);
    EXPECT_NEAR(vf / vn, series, 0.1 * series);
}

TEST(Ridged, IsNonNegativeAndBoundedWhenNormalized) {
    auto p = test::compile_ok(fractal_graph("ridged", R"(, "octaves": 6, "normalize": true)"));
    ASSERT_TRUE(p);
    const Cloud c = random_cloud(4096, 8.0f, 4);
    for (float v : eval_points(*p, c.x, c.y, c.z)) {
        ASSERT_GE(v, 0.0f);
        ASSERT_LE(v, 1.0f);
    }
}

TEST(Ridged, FirstOctaveIsTheSquaredRidge) {
    auto p = test::compile_ok(fractal_graph("ridged", R"(, "octaves": 1, "offset": 1)"));
    ASSERT_TRUE(p);
    const Cloud c = random_cloud(256, 4.0f, 5);
    const auto v = eval_points(*p, c.x, c.y, c.z);
    for (size_t i = 0; i < v.size(); ++i) {
        const double n = octave_noise(3.3f, 1.0, c.x[i], c.y[i], c.z[i]);
        ASSERT_NEAR(v[i], (1 - std::fabs(n)) * (1 - std::fabs(n)), 2e-5);
    }
}

TEST(Fractal, NormalizedTurbulenceStaysInUnitRange) {
    auto p = test::compile_ok(fractal_graph("turbulence", R"(, "octaves": 8, "normalize": true)"));
    ASSERT_TRUE(p);
    const Cloud c = random_cloud(4096, 8.0f, 6);
    for (float v : eval_points(*p, c.x, c.y, c.z)) {
        ASSERT_GE(v, 0.0f);
        ASSERT_LE(v, 1.0f);
    }
}

TEST(Fractal, TileableGraphRoundsLacunarity) {
    auto rounded = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin", "frequency": 3},
        "f": {"type": "fbm", "input": "n", "lacunarity": 2.3}}, "outputs": {"out": "f"}})");
    auto two = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin", "frequency": 3},
        "f": {"type": "fbm", "input": "n", "lacunarity": 2}}, "outputs": {"out": "f"}})");
    ASSERT_TRUE(rounded && two);
    const Cloud c = random_cloud(256, 1.0f, 7);
    EXPECT_EQ(eval_points(*rounded, c.x, c.y, c.z), eval_points(*two, c.x, c.y, c.z));
}

TEST(Fractal, PerOctaveRotationChangesTheResult) {
    auto plain = test::compile_ok(fractal_graph("fbm", ""));
    auto rotated = test::compile_ok(fractal_graph("fbm", R"(, "rotation": 37)"));
    ASSERT_TRUE(plain && rotated);
    const Cloud c = random_cloud(256, 2.0f, 8);
    EXPECT_NE(eval_points(*plain, c.x, c.y, c.z), eval_points(*rotated, c.x, c.y, c.z));
}

TEST(Billow, EqualsTheSumOfFoldedOctaves) {
    auto p = test::compile_ok(fractal_graph("billow", R"(, "octaves": 4, "lacunarity": 2, "gain": 0.5)"));
    ASSERT_TRUE(p);
    const Cloud c = random_cloud(1024, 4.0f, 9);
    const auto v = eval_points(*p, c.x, c.y, c.z);
    for (size_t i = 0; i < v.size(); ++i) {
        double expect = 0, amp = 1, scale = 1;
        for (int o = 0; o < 4; ++o) {
            const double f = 3.3f;
            const double n = octave_noise(f, scale, c.x[i], c.y[i], c.z[i]);
            expect += amp * (2 * std::fabs(n) - 1);
            amp *= 0.5;
            scale *= 2;
        }
        ASSERT_NEAR(v[i], expect, 4e-5) << i;
    }
}

/// A graph warping the position's x (or y, z) coordinate: its value minus the point's
/// coordinate is the displacement itself.
std::string warp_graph(const std::string& axis, const std::string& fields, bool tileable = false) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") + R"(, "nodes": {
        "p": {"type": "position", "axis": ")" +
           axis + R"("},
        "w": {"type": "domain_warp", "input": "p")" +
           fields + R"(}},
        "outputs": {"out": "w"}})";
}

std::vector<float> displacement(const Program& p, const Cloud& c, const std::vector<float>& coord,
                                bool planar = false) {
    auto v = eval_points(p, c.x, c.y, c.z, planar);
    for (size_t i = 0; i < v.size(); ++i) v[i] -= coord[i];
    return v;
}

TEST(DomainWarp, ZeroStrengthIsTheInput) {
    auto p = test::compile_ok(warp_graph("x", R"(, "strength": 0)"));
    ASSERT_TRUE(p);
    const Cloud c = random_cloud(512, 2.0f, 10);
    EXPECT_EQ(eval_points(*p, c.x, c.y, c.z), c.x);
}

TEST(DomainWarp, DisplacementIsLinearInStrengthAndDoesNotVanishOnTheTileBorder) {
    auto weak = test::compile_ok(warp_graph("y", R"(, "strength": 0.05, "frequency": 4, "octaves": 3)"));
    auto strong = test::compile_ok(warp_graph("y", R"(, "strength": 0.2, "frequency": 4, "octaves": 3)"));
    ASSERT_TRUE(weak && strong);
    const Cloud c = random_cloud(1024, 2.0f, 11);
    const auto d1 = displacement(*weak, c, c.y), d4 = displacement(*strong, c, c.y);
    double sum_sq = 0;
    for (size_t i = 0; i < d1.size(); ++i) {
        ASSERT_NEAR(d4[i], 4 * d1[i], 1e-5) << i;
        ASSERT_LE(std::fabs(d1[i]), 0.05 * (1 + 0.5 + 0.25) + 1e-6);  // |perlin| <= 1 per octave
        sum_sq += double(d1[i]) * d1[i];
    }
    EXPECT_GT(sum_sq / d1.size(), 1e-5);  // it does move the points
    // Perlin noise is 0 at its lattice points, and without each octave's lattice shift every
    // octave (lacunarity 2) would have one wherever the first does: the points on the tile
    // border's lattice lines (x and y multiples of 1/4) would stay where they are. Shifted,
    // they move about as much as any point.
    Cloud lattice;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j) {
            lattice.x.push_back(i * 0.25f);
            lattice.y.push_back(j * 0.25f);
            lattice.z.push_back(0.5f);
        }
    double lattice_sq = 0;
    for (float d : displacement(*strong, lattice, lattice.y)) lattice_sq += double(d) * d;
    EXPECT_GT(lattice_sq / lattice.size(), 0.25 * 16 * sum_sq / d1.size());
}

TEST(DomainWarp, AxesGetIndependentDisplacements) {
    const std::string fields = R"(, "strength": 0.1, "frequency": 3, "octaves": 2)";
    auto wx = test::compile_ok(warp_graph("x", fields)), wy = test::compile_ok(warp_graph("y", fields)),
         wz = test::compile_ok(warp_graph("z", fields));
    ASSERT_TRUE(wx && wy && wz);
    const Cloud c = random_cloud(8192, 6.0f, 12);
    const auto dx = displacement(*wx, c, c.x), dy = displacement(*wy, c, c.y), dz = displacement(*wz, c, c.z);
    auto correlation = [](const std::vector<float>& a, const std::vector<float>& b) {
        double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
        for (size_t i = 0; i < a.size(); ++i) {
            sa += a[i], sb += b[i], sab += double(a[i]) * b[i], saa += double(a[i]) * a[i],
                sbb += double(b[i]) * b[i];
        }
        const double n = a.size(), cov = sab / n - sa / n * sb / n;
        return cov / std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
    };
    EXPECT_LT(std::fabs(correlation(dx, dy)), 0.1);
    EXPECT_LT(std::fabs(correlation(dx, dz)), 0.1);
    EXPECT_LT(std::fabs(correlation(dy, dz)), 0.1);
}

TEST(DomainWarp, KeepsTwoDimensionalBakesOnTheirPlane) {
    auto p = test::compile_ok(warp_graph("z", R"(, "strength": 0.5)"));
    ASSERT_TRUE(p);
    Cloud c = random_cloud(256, 1.0f, 13);
    std::fill(c.z.begin(), c.z.end(), 0.25f);
    for (float v : eval_points(*p, c.x, c.y, c.z, /*planar=*/true)) ASSERT_EQ(v, 0.25f);
}

TEST(DomainWarp, TiledWarpOfATilingInputTiles) {
    // Non-integer settings are rounded in a tileable graph, and the warped perlin still
    // repeats with the unit square.
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin", "frequency": 5},
        "w": {"type": "domain_warp", "input": "n", "strength": 0.3, "frequency": 2.6, "lacunarity": 2.2}},
        "outputs": {"out": "w"}})");
    ASSERT_TRUE(p);
    Cloud c = random_cloud(512, 1.0f, 14), shifted = c;
    std::fill(c.z.begin(), c.z.end(), 0.0f);
    shifted.z = c.z;
    for (size_t i = 0; i < c.x.size(); ++i) {
        shifted.x[i] += 1.0f;
        shifted.y[i] -= 2.0f;
    }
    const auto a = eval_points(*p, c.x, c.y, c.z, true),
               b = eval_points(*p, shifted.x, shifted.y, shifted.z, true);
    for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-4) << i;
    const Diagnostics d = test::compile_diags(R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin", "frequency": 5},
        "w": {"type": "domain_warp", "input": "n", "frequency": 2.6}}, "outputs": {"out": "w"}})");
    EXPECT_NE(d.format().find("field 'frequency' is rounded to 3 so that the warp tiles"), std::string::npos)
        << d.format();
}

}  // namespace
}  // namespace texgraph
