// Pattern nodes against their analytic definitions: values at known points, areas, per-cell
// randomness, tiling across the wrap, and tile's repetition of its input.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

using test::Points;

/// Channel planes of output 0 at the points. `planar`: blocks of a 2D bake (z_const at
/// z = 0, the z values are ignored); otherwise 3D points.
std::vector<std::vector<float>> eval_at(const Program& p, Points pts, bool planar = true) {
    if (planar) std::fill(pts.z.begin(), pts.z.end(), 0.0f);
    return test::eval_channels(p, pts, planar);
}

/// Output 0 (channel 0) at one planar point.
float value_at(const Program& p, float x, float y) {
    Points pts;
    pts.add(x, y);
    return eval_at(p, pts)[0][0];
}

/// A graph whose output is node "n" of the given fields (and any `extra` nodes).
std::string node_graph(const std::string& fields, bool tileable = true, const std::string& extra = "") {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {)" + extra + R"("n": {)" + fields + R"(}}, "outputs": {"out": "n"}})";
}

/// One point per cell of a res x res grid over the unit square, jittered within the cell:
/// an area estimate with an error far below plain Monte Carlo's.
Points stratified(int res, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    Points p;
    for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) p.add((i + d(rng)) / res, (j + d(rng)) / res);
    return p;
}

double mean(const std::vector<float>& v) {
    double s = 0.0;
    for (float f : v) s += f;
    return s / v.size();
}

bool has_warning(const Diagnostics& d, const std::string& field) {
    for (const auto& item : d.items())
        if (item.severity == Severity::Warning && item.field == field) return true;
    return false;
}

// ---------------------------------------------------------------------------------------

TEST(Checker, ValuesAtKnownPoints) {
    auto p = test::compile_ok(node_graph(R"("type": "checker", "squares": 4, "a": 0.2, "b": 0.7)"));
    ASSERT_TRUE(p);
    EXPECT_EQ(value_at(*p, 0.1f, 0.1f), 0.2f);    // cell (0, 0): even
    EXPECT_EQ(value_at(*p, 0.3f, 0.1f), 0.7f);    // (1, 0)
    EXPECT_EQ(value_at(*p, 0.1f, 0.3f), 0.7f);    // (0, 1)
    EXPECT_EQ(value_at(*p, 0.3f, 0.3f), 0.2f);    // (1, 1)
    EXPECT_EQ(value_at(*p, 0.99f, 0.01f), 0.7f);  // (3, 0)
}

TEST(Checker, PerAxisCountsAndColourInputs) {
    auto p =
        test::compile_ok(node_graph(R"("type": "checker", "squares": [2, 3, 1], "a": [1, 0, 0], "b": "g")",
                                    false, R"("g": {"type": "constant", "value": [0, 0.5, 1]},)"));
    ASSERT_TRUE(p);
    Points pts;
    pts.add(0.25f, 0.1f);  // (0, 0): a
    pts.add(0.75f, 0.1f);  // (1, 0): b
    pts.add(0.25f, 0.5f);  // (0, 1): b
    pts.add(0.75f, 0.9f);  // (1, 2): b
    const auto v = eval_at(*p, pts);
    ASSERT_EQ(v.size(), 3u);
    const float expect[4][3] = {{1, 0, 0}, {0, 0.5f, 1}, {0, 0.5f, 1}, {0, 0.5f, 1}};
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(v[c][i], expect[i][c]) << i << " " << c;
}

TEST(Checker, SolidCellsHaveTheParityOfTheirThreeIndices) {
    auto p = test::compile_ok(node_graph(R"("type": "checker", "squares": [4, 6, 8])"));
    ASSERT_TRUE(p);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    Points pts;
    for (int i = 0; i < 4000; ++i) pts.add(d(rng), d(rng), d(rng));
    const auto v = eval_at(*p, pts, false);
    for (size_t i = 0; i < pts.size(); ++i) {
        const long parity =
            (static_cast<long>(std::floor(4.0f * pts.x[i])) + static_cast<long>(std::floor(6.0f * pts.y[i])) +
             static_cast<long>(std::floor(8.0f * pts.z[i]))) &
            1;
        ASSERT_EQ(v[0][i], static_cast<float>(parity)) << i;
    }
    // A planar (2D bake) block is the z = 0 slice of the same solid.
    const auto planar = eval_at(*p, pts, true);
    Points flat = pts;
    std::fill(flat.z.begin(), flat.z.end(), 0.0f);
    EXPECT_EQ(planar[0], eval_at(*p, flat, false)[0]);
}

TEST(Checker, TileableGraphRoundsTheCountAndWarns) {
    const std::string g = node_graph(R"("type": "checker", "squares": 3.6)");
    EXPECT_TRUE(has_warning(test::compile_diags(g), "squares"));
    auto rounded = test::compile_ok(g);
    auto four = test::compile_ok(node_graph(R"("type": "checker", "squares": 4)"));
    ASSERT_TRUE(rounded && four);
    const Points pts = stratified(32, 1);
    EXPECT_EQ(eval_at(*rounded, pts)[0], eval_at(*four, pts)[0]);
    EXPECT_TRUE(
        has_warning(test::compile_diags(node_graph(R"("type": "checker", "squares": 5)")), "squares"));
    EXPECT_FALSE(
        has_warning(test::compile_diags(node_graph(R"("type": "checker", "squares": 6)")), "squares"));
}

// ---------------------------------------------------------------------------------------

TEST(Bricks, MortarCoversItsAnalyticArea) {
    // 4 x 8 bricks of 0.25 x 0.125 with joints 0.02 wide: each cell keeps a 0.23 x 0.105 brick.
    auto p = test::compile_ok(
        node_graph(R"("type": "bricks", "columns": 4, "rows": 8, "mortar": 0.02, "output": "mask")"));
    ASSERT_TRUE(p);
    const double mortar = 1.0 - (0.25 - 0.02) * (0.125 - 0.02) / (0.25 * 0.125);
    EXPECT_NEAR(1.0 - mean(eval_at(*p, stratified(512, 2))[0]), mortar, 1e-3);
}

TEST(Bricks, RandomValueIsConstantWithinABrickAndDiffersBetweenBricks) {
    auto p = test::compile_ok(node_graph(
        R"("type": "bricks", "columns": 4, "rows": 8, "offset": 0, "output": "random", "seed": 3)"));
    ASSERT_TRUE(p);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> d(0.02f, 0.98f);  // within a cell, mortar included
    std::set<float> values;
    for (int row = 0; row < 8; ++row)
        for (int col = 0; col < 4; ++col) {
            Points pts;
            for (int k = 0; k < 64; ++k) pts.add((col + d(rng)) / 4.0f, (row + d(rng)) / 8.0f);
            const auto v = eval_at(*p, pts)[0];
            for (float f : v) ASSERT_EQ(f, v[0]) << "brick " << col << ", " << row;
            EXPECT_GE(v[0], 0.0f);
            EXPECT_LT(v[0], 1.0f);
            values.insert(v[0]);
        }
    EXPECT_EQ(values.size(), 32u);  // 32 bricks, 32 different values
    // The values look uniform: their mean is near 1/2 (sd of the mean of 32 is 0.05).
    double s = 0;
    for (float f : values) s += f;
    EXPECT_NEAR(s / 32, 0.5, 0.2);
}

TEST(Bricks, OddRowsShiftByTheOffset) {
    auto mask = test::compile_ok(node_graph(
        R"("type": "bricks", "columns": 4, "rows": 8, "offset": 0.5, "mortar": 0.02, "output": "mask")"));
    auto random = test::compile_ok(
        node_graph(R"("type": "bricks", "columns": 4, "rows": 8, "offset": 0.5, "output": "random")"));
    ASSERT_TRUE(mask && random);
    const float row0 = 0.0625f, row1 = 0.1875f;
    // Row 0 has joints at x = k / 4; row 1 at 1/8 + k / 4.
    EXPECT_EQ(value_at(*mask, 0.25f, row0), 0.0f);
    EXPECT_EQ(value_at(*mask, 0.25f, row1), 1.0f);
    EXPECT_EQ(value_at(*mask, 0.125f, row0), 1.0f);
    EXPECT_EQ(value_at(*mask, 0.125f, row1), 0.0f);
    // x = 0.2 and 0.3 lie in two bricks of row 0 but in one brick of row 1.
    EXPECT_NE(value_at(*random, 0.2f, row0), value_at(*random, 0.3f, row0));
    EXPECT_EQ(value_at(*random, 0.2f, row1), value_at(*random, 0.3f, row1));
    // Row 1's brick across the tile's edge (x from 7/8 to 9/8) is one brick on both sides.
    EXPECT_EQ(value_at(*random, 0.95f, row1), value_at(*random, 0.05f, row1));
    EXPECT_NE(value_at(*random, 0.95f, row0), value_at(*random, 0.05f, row0));
}

TEST(Bricks, HeightIsTheMaskLoweredByTheBricksRandomValue) {
    const std::string common =
        R"("type": "bricks", "mortar": 0.03, "bevel": 0.02, "variation": 0.4, "seed": 9)";
    auto height = test::compile_ok(node_graph(common));
    auto mask = test::compile_ok(node_graph(common + R"(, "output": "mask")"));
    auto random = test::compile_ok(node_graph(common + R"(, "output": "random")"));
    ASSERT_TRUE(height && mask && random);
    const Points pts = stratified(64, 4);
    const auto h = eval_at(*height, pts)[0], m = eval_at(*mask, pts)[0], r = eval_at(*random, pts)[0];
    bool sloped = false;
    for (size_t i = 0; i < pts.size(); ++i) {
        ASSERT_FLOAT_EQ(h[i], m[i] * (1.0f - 0.4f * r[i])) << i;
        sloped = sloped || (m[i] > 0.0f && m[i] < 1.0f);
    }
    EXPECT_TRUE(sloped);  // the bevel ramps
    // The bevel rises linearly: 0.01 inside the mortar's edge (0.015 from the joint) is half way.
    EXPECT_NEAR(value_at(*mask, 0.25f + 0.015f + 0.01f, 0.0625f), 0.5f, 1e-4);
}

TEST(Bricks, IdsNumberTheBricksOfTheTile) {
    auto p = test::compile_ok(
        node_graph(R"("type": "bricks", "columns": 2, "rows": 2, "offset": 0, "output": "id")"));
    ASSERT_TRUE(p);
    EXPECT_EQ(value_at(*p, 0.25f, 0.25f), 0.0f);
    EXPECT_EQ(value_at(*p, 0.75f, 0.25f), 0.25f);
    EXPECT_EQ(value_at(*p, 0.25f, 0.75f), 0.5f);
    EXPECT_EQ(value_at(*p, 0.75f, 0.75f), 0.75f);
}

TEST(Bricks, WarnsWhenMortarFillsTheBrickOrOddRowsMeetAtTheSeam) {
    EXPECT_TRUE(has_warning(test::compile_diags(node_graph(R"("type": "bricks", "rows": 8, "mortar": 0.2)")),
                            "mortar"));
    EXPECT_TRUE(has_warning(test::compile_diags(node_graph(R"("type": "bricks", "rows": 7)")), "rows"));
    EXPECT_FALSE(
        has_warning(test::compile_diags(node_graph(R"("type": "bricks", "rows": 7, "offset": 0)")), "rows"));
}

// ---------------------------------------------------------------------------------------

TEST(Gradient, LinearDefaultIsU) {
    auto p = test::compile_ok(node_graph(R"("type": "gradient")"));
    ASSERT_TRUE(p);
    for (float u : {0.05f, 0.3f, 0.5f, 0.77f, 0.99f}) EXPECT_NEAR(value_at(*p, u, 0.4f), u, 1e-6) << u;
}

TEST(Gradient, LinearExtendModes) {
    auto repeat = test::compile_ok(node_graph(R"("type": "gradient", "direction": [2, 0, 0])"));
    auto clamp = test::compile_ok(
        node_graph(R"("type": "gradient", "direction": [0, 2, 0], "extend": "clamp")", false));
    auto mirror =
        test::compile_ok(node_graph(R"("type": "gradient", "direction": [2, 0, 0], "extend": "mirror")"));
    ASSERT_TRUE(repeat && clamp && mirror);
    // t = 0.5 + 2 (x - 0.5) = 2x - 0.5.
    EXPECT_NEAR(value_at(*repeat, 0.3f, 0.5f), 0.1f, 1e-6);
    EXPECT_NEAR(value_at(*repeat, 0.1f, 0.5f), 0.7f, 1e-6);  // -0.3 repeats to 0.7
    EXPECT_NEAR(value_at(*repeat, 0.9f, 0.5f), 0.3f, 1e-6);  // 1.3 to 0.3
    EXPECT_EQ(value_at(*clamp, 0.5f, 0.1f), 0.0f);
    EXPECT_NEAR(value_at(*clamp, 0.5f, 0.6f), 0.7f, 1e-6);
    EXPECT_EQ(value_at(*clamp, 0.5f, 0.9f), 1.0f);
    EXPECT_NEAR(value_at(*mirror, 0.1f, 0.5f), 0.3f, 1e-6);  // -0.3 mirrors to 0.3
    EXPECT_NEAR(value_at(*mirror, 0.9f, 0.5f), 0.7f, 1e-6);  // 1.3 to 0.7
    EXPECT_NEAR(value_at(*mirror, 0.6f, 0.5f), 0.7f, 1e-6);
}

TEST(Gradient, LinearAlongADirectionIn3D) {
    auto p = test::compile_ok(
        node_graph(R"("type": "gradient", "direction": [0.25, 0, 0.5], "center": [0.5, 0.5, 0.5])", false));
    ASSERT_TRUE(p);
    Points pts;
    pts.add(0.5f, 0.1f, 0.5f);
    pts.add(0.9f, 0.7f, 0.5f);
    pts.add(0.5f, 0.5f, 0.9f);
    pts.add(0.1f, 0.2f, 0.3f);
    const auto v = eval_at(*p, pts, false)[0];
    for (size_t i = 0; i < pts.size(); ++i)
        EXPECT_NEAR(v[i], 0.5 + 0.25 * (pts.x[i] - 0.5) + 0.5 * (pts.z[i] - 0.5), 1e-6) << i;
}

TEST(Gradient, RadialIsTheDistanceOverTheRadius) {
    auto flat = test::compile_ok(
        node_graph(R"("type": "gradient", "mode": "radial", "radius": 0.4, "extend": "clamp")", false));
    auto solid = test::compile_ok(node_graph(
        R"("type": "gradient", "mode": "radial", "radius": 2, "center": [0.5, 0.5, 0.5], "extend": "clamp")",
        false));
    ASSERT_TRUE(flat && solid);
    EXPECT_NEAR(value_at(*flat, 0.5f, 0.5f), 0.0f, 1e-7);
    EXPECT_NEAR(value_at(*flat, 0.8f, 0.5f), 0.75f, 1e-6);
    EXPECT_NEAR(value_at(*flat, 0.5f + 0.12f, 0.5f + 0.16f), 0.5f, 1e-6);  // 3-4-5: distance 0.2
    EXPECT_EQ(value_at(*flat, 0.0f, 0.0f), 1.0f);
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> d(-1.0f, 2.0f);
    Points pts;
    for (int i = 0; i < 256; ++i) pts.add(d(rng), d(rng), d(rng));
    const auto v = eval_at(*solid, pts, false)[0];
    for (size_t i = 0; i < pts.size(); ++i) {
        const double r = std::sqrt(std::pow(pts.x[i] - 0.5, 2) + std::pow(pts.y[i] - 0.5, 2) +
                                   std::pow(pts.z[i] - 0.5, 2));
        ASSERT_NEAR(v[i], std::min(1.0, r / 2), 1e-6) << i;
    }
}

TEST(Gradient, AngularAtTheFourAxisDirections) {
    auto p = test::compile_ok(node_graph(R"("type": "gradient", "mode": "angular")", false));
    auto turned =
        test::compile_ok(node_graph(R"("type": "gradient", "mode": "angular", "rotation": 90)", false));
    ASSERT_TRUE(p && turned);
    EXPECT_NEAR(value_at(*p, 0.8f, 0.5f), 0.0f, 1e-6);   // +x
    EXPECT_NEAR(value_at(*p, 0.5f, 0.8f), 0.25f, 1e-6);  // +y (down the image)
    EXPECT_NEAR(value_at(*p, 0.2f, 0.5f), 0.5f, 1e-6);   // -x
    EXPECT_NEAR(value_at(*p, 0.5f, 0.2f), 0.75f, 1e-6);  // -y
    EXPECT_NEAR(value_at(*p, 0.7f, 0.7f), 0.125f, 1e-6);
    EXPECT_NEAR(value_at(*turned, 0.5f, 0.8f), 0.0f, 1e-6);
    EXPECT_NEAR(value_at(*turned, 0.8f, 0.5f), 0.75f, 1e-6);
}

TEST(Gradient, AngularIsTheAngleInTurnsEverywhere) {
    auto p = test::compile_ok(node_graph(R"("type": "gradient", "mode": "angular", "rotation": 30)", false));
    ASSERT_TRUE(p);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> d(-1.0f, 2.0f);
    Points pts;
    for (int i = 0; i < 4000; ++i) pts.add(d(rng), d(rng));
    const auto v = eval_at(*p, pts)[0];
    for (size_t i = 0; i < pts.size(); ++i) {
        double t = std::atan2(double(pts.y[i]) - 0.5, double(pts.x[i]) - 0.5) / (2 * M_PI) - 30.0 / 360.0;
        t -= std::floor(t);
        // Compare on the circle: 0.9999999 and 0 are the same direction.
        const double diff = std::fabs(v[i] - t);
        ASSERT_LT(std::min(diff, 1.0 - diff), 2e-7) << pts.x[i] << ", " << pts.y[i];
        ASSERT_GE(v[i], 0.0f);
        ASSERT_LT(v[i], 1.0f);
    }
}

TEST(Gradient, WarnsWhereItDoesNotTile) {
    EXPECT_FALSE(has_warning(test::compile_diags(node_graph(R"("type": "gradient", "direction": [2, 1, 0])")),
                             "direction"));
    EXPECT_TRUE(
        has_warning(test::compile_diags(node_graph(R"("type": "gradient", "direction": 1.5)")), "direction"));
    EXPECT_TRUE(has_warning(test::compile_diags(node_graph(R"("type": "gradient", "extend": "clamp")")),
                            "direction"));
    EXPECT_TRUE(has_warning(test::compile_diags(node_graph(R"("type": "gradient", "extend": "mirror")")),
                            "direction"));
    EXPECT_TRUE(
        has_warning(test::compile_diags(node_graph(R"("type": "gradient", "mode": "radial")")), "mode"));
    EXPECT_TRUE(
        has_warning(test::compile_diags(node_graph(R"("type": "gradient", "mode": "angular")")), "mode"));
    EXPECT_FALSE(has_warning(
        test::compile_diags(node_graph(R"("type": "gradient", "mode": "radial")", false)), "mode"));
}

// ---------------------------------------------------------------------------------------

TEST(Shape, InsideAndOutsideAtKnownPoints) {
    auto disc = test::compile_ok(node_graph(R"("type": "shape", "size": 0.3, "softness": 0)"));
    auto triangle = test::compile_ok(
        node_graph(R"("type": "shape", "kind": "polygon", "sides": 3, "size": 0.3, "softness": 0)"));
    auto star = test::compile_ok(node_graph(
        R"("type": "shape", "kind": "star", "points": 4, "inner_radius": 0.25, "size": 0.4, "softness": 0)"));
    ASSERT_TRUE(disc && triangle && star);
    EXPECT_EQ(value_at(*disc, 0.5f, 0.5f), 1.0f);
    EXPECT_EQ(value_at(*disc, 0.79f, 0.5f), 1.0f);
    EXPECT_EQ(value_at(*disc, 0.81f, 0.5f), 0.0f);
    EXPECT_EQ(value_at(*disc, 0.72f, 0.72f), 0.0f);  // 0.311 from the centre
    // Rotation 0 puts a vertex straight up: (0.5, 0.2); the opposite edge is at the apothem,
    // 0.3 cos 60 = 0.15 below the centre.
    EXPECT_EQ(value_at(*triangle, 0.5f, 0.21f), 1.0f);
    EXPECT_EQ(value_at(*triangle, 0.5f, 0.64f), 1.0f);
    EXPECT_EQ(value_at(*triangle, 0.5f, 0.66f), 0.0f);
    EXPECT_EQ(value_at(*triangle, 0.3f, 0.35f), 0.0f);  // beside the upper vertex
    // A four-pointed star with points up, down, left, right; its inner vertices at 0.1 on
    // the diagonals.
    EXPECT_EQ(value_at(*star, 0.5f, 0.11f), 1.0f);
    EXPECT_EQ(value_at(*star, 0.89f, 0.5f), 1.0f);
    EXPECT_EQ(value_at(*star, 0.5f + 0.06f, 0.5f + 0.06f), 1.0f);  // 0.085 along the diagonal
    EXPECT_EQ(value_at(*star, 0.5f + 0.08f, 0.5f + 0.08f), 0.0f);  // 0.113
    EXPECT_EQ(value_at(*star, 0.7f, 0.3f), 0.0f);
}

TEST(Shape, AreasMatchTheirFormulas) {
    const Points pts = stratified(512, 7);
    struct Case {
        std::string fields;
        double area;
    };
    const double pi = M_PI;
    const std::vector<Case> cases = {
        {R"("kind": "disc", "size": 0.3)", pi * 0.09},
        {R"("kind": "polygon", "sides": 6, "size": 0.35, "rotation": 17)",
         3 * 0.35 * 0.35 * std::sin(pi / 3)},
        {R"("kind": "polygon", "sides": 5, "size": 0.4)", 2.5 * 0.16 * std::sin(2 * pi / 5)},
        {R"("kind": "star", "points": 5, "size": 0.4, "inner_radius": 0.4)",
         5 * 0.4 * 0.16 * std::sin(pi / 5)},
        {R"("kind": "star", "points": 7, "size": 0.3, "inner_radius": 0.6, "rotation": 33)",
         7 * 0.3 * 0.18 * std::sin(pi / 7)},
    };
    for (const Case& c : cases)
        for (const char* softness : {"0", "0.02"}) {
            SCOPED_TRACE(c.fields + ", softness " + softness);
            auto p = test::compile_ok(
                node_graph(R"("type": "shape", )" + c.fields + ", \"softness\": " + softness));
            ASSERT_TRUE(p);
            // A linear edge centred on the outline keeps the area, up to the curvature of the
            // outline across the edge's width.
            EXPECT_NEAR(mean(eval_at(*p, pts)[0]), c.area, 0.003 * c.area);
        }
}

TEST(Shape, SoftEdgeIsALinearRampAcrossTheOutline) {
    auto p = test::compile_ok(node_graph(R"("type": "shape", "size": 0.3, "softness": 0.04)"));
    ASSERT_TRUE(p);
    EXPECT_NEAR(value_at(*p, 0.8f, 0.5f), 0.5f, 1e-5);
    EXPECT_NEAR(value_at(*p, 0.81f, 0.5f), 0.25f, 1e-5);
    EXPECT_NEAR(value_at(*p, 0.79f, 0.5f), 0.75f, 1e-5);
    EXPECT_EQ(value_at(*p, 0.83f, 0.5f), 0.0f);
    EXPECT_EQ(value_at(*p, 0.77f, 0.5f), 1.0f);
}

TEST(Shape, WrapsAroundTheTileOnlyInTileableGraphs) {
    const std::string fields = R"("type": "shape", "center": [0.95, 0.5, 0], "size": 0.1, "softness": 0)";
    auto tiled = test::compile_ok(node_graph(fields));
    auto single = test::compile_ok(node_graph(fields, false));
    ASSERT_TRUE(tiled && single);
    EXPECT_EQ(value_at(*tiled, 0.02f, 0.5f), 1.0f);
    EXPECT_EQ(value_at(*single, 0.02f, 0.5f), 0.0f);
    EXPECT_EQ(value_at(*single, 0.9f, 0.5f), 1.0f);
    // Wider than the tile: only the nearest copy counts, so the shape is cut, and check says so.
    EXPECT_TRUE(has_warning(test::compile_diags(node_graph(R"("type": "shape", "size": 0.6)")), "size"));
    EXPECT_FALSE(
        has_warning(test::compile_diags(node_graph(R"("type": "shape", "size": 0.6)", false)), "size"));
    EXPECT_FALSE(has_warning(test::compile_diags(node_graph(R"("type": "shape")")), "size"));
}

// ---------------------------------------------------------------------------------------

TEST(Tile, IsTheInputAtFractOfCountTimesP) {
    const std::string perlin = R"("src": {"type": "perlin", "frequency": 4, "seed": 5},)";
    auto tiled =
        test::compile_ok(node_graph(R"("type": "tile", "input": "src", "count": [3, 2, 1])", true, perlin));
    auto plain =
        test::compile_ok(R"({"texgraph": 1, "nodes": {"n": {"type": "perlin", "frequency": 4, "seed": 5}},
        "outputs": {"out": "n"}})");
    ASSERT_TRUE(tiled && plain);
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> d(-1.0f, 2.0f);
    Points pts, inner;
    auto fract = [](float v) {  // as the node computes it
        const float f = v - std::floor(v);
        return f < 1.0f ? f : 0.0f;
    };
    for (int i = 0; i < 2000; ++i) {
        pts.add(d(rng), d(rng), d(rng));
        inner.add(fract(3.0f * pts.x.back()), fract(2.0f * pts.y.back()), fract(pts.z.back()));
    }
    EXPECT_EQ(eval_at(*tiled, pts, false)[0], eval_at(*plain, inner, false)[0]);
    // Planar blocks: z stays 0.
    const auto planar = eval_at(*tiled, pts, true)[0];
    EXPECT_EQ(planar, eval_at(*plain, inner, true)[0]);
}

TEST(Tile, RepeatsWithPeriodOneOverTheCount) {
    auto p = test::compile_ok(node_graph(R"("type": "tile", "input": "f", "count": [4, 3, 1])", true,
                                         R"("src": {"type": "perlin", "frequency": 3, "seed": 1},
                                            "f": {"type": "fbm", "input": "src", "octaves": 4},)"));
    ASSERT_TRUE(p);
    Points a, b;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> d(0.0f, 0.7f);
    for (int i = 0; i < 500; ++i) {
        a.add(d(rng), d(rng));
        b.add(a.x.back() + 0.25f, a.y.back() + 1.0f / 3.0f);  // one copy right, one down
    }
    const auto va = eval_at(*p, a)[0], vb = eval_at(*p, b)[0];
    for (size_t i = 0; i < va.size(); ++i) ASSERT_NEAR(va[i], vb[i], 2e-3) << i;
}

TEST(Tile, TileableGraphRoundsTheCount) {
    const std::string src = R"("src": {"type": "perlin", "frequency": 2},)";
    const std::string g = node_graph(R"("type": "tile", "input": "src", "count": 2.6)", true, src);
    EXPECT_TRUE(has_warning(test::compile_diags(g), "count"));
    auto rounded = test::compile_ok(g);
    auto three = test::compile_ok(node_graph(R"("type": "tile", "input": "src", "count": 3)", true, src));
    ASSERT_TRUE(rounded && three);
    const Points pts = stratified(16, 10);
    EXPECT_EQ(eval_at(*rounded, pts)[0], eval_at(*three, pts)[0]);
}

}  // namespace
}  // namespace texgraph
