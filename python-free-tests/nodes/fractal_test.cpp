// Fractal sums against their formulas and statistics.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// Evaluates output 0 of a program at 3D points (not a 2D bake: z varies).
std::vector<float> eval_points(const Program& p, const std::vector<float>& x, const std::vector<float>& y,
                               const std::vector<float>& z) {
    EvalContext ctx(p);
    std::vector<float> out;
    for (size_t first = 0; first < x.size(); first += kMaxBlock) {
        const Block b = ctx.block(x.data() + first, y.data() + first, z.data() + first,
                                  std::min(kMaxBlock, x.size() - first));
        const Value v = ctx.input(p.outputs()[0].source, b);
        out.insert(out.end(), v.plane(0), v.plane(0) + b.n);
    }
    return out;
}

struct Cloud {
    std::vector<float> x, y, z;
};

Cloud random_cloud(size_t n, float extent, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0.0f, extent);
    Cloud c;
    for (size_t i = 0; i < n; ++i) {
        c.x.push_back(d(rng));
        c.y.push_back(d(rng));
        c.z.push_back(d(rng));
    }
    return c;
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
            expect += amp * std::fabs(noise::improved_noise(f * (scale * c.x[i]), f * (scale * c.y[i]),
                                                            f * (scale * c.z[i])));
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
        const double n = noise::improved_noise(3.3f * c.x[i], 3.3f * c.y[i], 3.3f * c.z[i]);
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

}  // namespace
}  // namespace texgraph
