// Colour and point-wise maths nodes against their formulas: ramp interpolation, blend modes
// (W3C Compositing and Blending Level 1), levels, HSV adjustment, channel combine and split,
// smoothstep and threshold.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

using test::Points;
using test::random_points;

/// Channel planes of output 0 at 3D points.
std::vector<std::vector<float>> eval_at(const Program& p, const Points& pts) {
    return test::eval_channels(p, pts);
}

/// A non-tileable graph (position does not tile) with x, y, z and xyz position nodes, plus
/// node "n" of the given fields as its output.
std::unique_ptr<Program> graph(const std::string& fields, const std::string& extra = "") {
    return test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "x": {"type": "position", "axis": "x"}, "y": {"type": "position", "axis": "y"},
        "z": {"type": "position", "axis": "z"}, "xyz": {"type": "position"},)" +
                            extra + R"("n": {)" + fields + R"(}}, "outputs": {"out": "n"}})");
}

/// Channel 0 of output 0 at x = each value.
std::vector<float> at_x(const Program& p, const std::vector<float>& xs) {
    Points pts;
    for (float x : xs) pts.add(x);
    return eval_at(p, pts)[0];
}

// ---------------------------------------------------------------------------------------

constexpr const char* kStops = R"("stops": [[0, 0.1], [0.5, 0.6], [1, 0.9]])";

TEST(Ramp, LinearIsTheDefaultAndUnchanged) {
    auto plain = graph(std::string(R"("type": "ramp", "input": "x", )") + kStops);
    auto linear = graph(std::string(R"("type": "ramp", "input": "x", "interpolation": "linear", )") + kStops);
    ASSERT_TRUE(plain && linear);
    const std::vector<float> xs = {-1.0f, 0.0f, 0.125f, 0.25f, 0.5f, 0.75f, 1.0f, 2.0f};
    const auto v = at_x(*plain, xs);
    const float expect[] = {0.1f, 0.1f, 0.225f, 0.35f, 0.6f, 0.75f, 0.9f, 0.9f};
    for (size_t i = 0; i < xs.size(); ++i) EXPECT_NEAR(v[i], expect[i], 1e-6) << xs[i];
    EXPECT_EQ(v, at_x(*linear, xs));
}

TEST(Ramp, ConstantHoldsTheStopBelow) {
    auto p = graph(std::string(R"("type": "ramp", "input": "x", "interpolation": "constant", )") + kStops);
    ASSERT_TRUE(p);
    const auto v = at_x(*p, {-1.0f, 0.0f, 0.25f, 0.4999f, 0.5f, 0.75f, 0.9999f, 1.0f, 2.0f});
    const std::vector<float> expect = {0.1f, 0.1f, 0.1f, 0.1f, 0.6f, 0.6f, 0.6f, 0.9f, 0.9f};
    EXPECT_EQ(v, expect);
}

TEST(Ramp, SmoothIsASmoothstepBetweenStops) {
    auto p = graph(std::string(R"("type": "ramp", "input": "x", "interpolation": "smooth", )") + kStops);
    ASSERT_TRUE(p);
    const auto v = at_x(*p, {0.0f, 0.125f, 0.25f, 0.5f, 0.75f, 1.0f});
    const double expect[] = {0.1, 0.1 + 0.5 * 0.15625, 0.35, 0.6, 0.75, 0.9};
    for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], expect[i], 1e-6) << i;
    // Flat at the stops: the slope just either side of 0.5 is near zero.
    const auto w = at_x(*p, {0.499f, 0.501f});
    EXPECT_NEAR(w[0], 0.6f, 1e-5);
    EXPECT_NEAR(w[1], 0.6f, 1e-5);
}

// ---------------------------------------------------------------------------------------

/// The W3C separable blend modes and texgraph's arithmetic ones, written from the spec.
double reference_blend(const std::string& mode, double cb, double cs) {
    auto multiply = [](double a, double b) { return a * b; };
    auto screen = [](double a, double b) { return a + b - a * b; };
    auto hard_light = [&](double b, double s) {
        return s <= 0.5 ? multiply(b, 2 * s) : screen(b, 2 * s - 1);
    };
    if (mode == "normal") return cs;
    if (mode == "multiply") return multiply(cb, cs);
    if (mode == "screen") return screen(cb, cs);
    if (mode == "overlay") return hard_light(cs, cb);
    if (mode == "hard_light") return hard_light(cb, cs);
    if (mode == "soft_light") {
        if (cs <= 0.5) return cb - (1 - 2 * cs) * cb * (1 - cb);
        const double d = cb <= 0.25 ? ((16 * cb - 12) * cb + 4) * cb : std::sqrt(cb);
        return cb + (2 * cs - 1) * (d - cb);
    }
    if (mode == "darken") return std::min(cb, cs);
    if (mode == "lighten") return std::max(cb, cs);
    if (mode == "color_dodge") return cb == 0 ? 0 : cs >= 1 ? 1 : std::min(1.0, cb / (1 - cs));
    if (mode == "color_burn") return cb == 1 ? 1 : cs <= 0 ? 0 : 1 - std::min(1.0, (1 - cb) / cs);
    if (mode == "difference") return std::fabs(cb - cs);
    if (mode == "exclusion") return cb + cs - 2 * cb * cs;
    if (mode == "add") return cb + cs;
    if (mode == "subtract") return cb - cs;
    if (mode == "divide") return cs == 0 ? 0 : cb / cs;
    ADD_FAILURE() << "no reference for " << mode;
    return 0;
}

const std::vector<std::string> kModes = {"normal",     "multiply",  "screen",  "overlay",     "hard_light",
                                         "soft_light", "darken",    "lighten", "color_dodge", "color_burn",
                                         "difference", "exclusion", "add",     "subtract",    "divide"};

TEST(Blend, ModesMatchTheirFormulas) {
    Points pts;  // background = x, foreground = y over a grid of [0, 1]^2
    for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j) pts.add(i / 20.0f, j / 20.0f);
    for (const auto& mode : kModes) {
        SCOPED_TRACE(mode);
        auto p = graph(R"("type": "blend", "background": "x", "foreground": "y", "mode": ")" + mode + "\"");
        ASSERT_TRUE(p);
        const auto v = eval_at(*p, pts)[0];
        for (size_t i = 0; i < pts.size(); ++i)
            ASSERT_NEAR(v[i], reference_blend(mode, pts.x[i], pts.y[i]), 2e-6)
                << "background " << pts.x[i] << ", foreground " << pts.y[i];
    }
}

TEST(Blend, OpacityMixesTheBlendOverTheBackground) {
    auto p =
        graph(R"("type": "blend", "background": "x", "foreground": "y", "opacity": "z", "mode": "screen")");
    ASSERT_TRUE(p);
    const Points pts = random_points(500, 0.0f, 1.0f, 1);
    const auto v = eval_at(*p, pts)[0];
    for (size_t i = 0; i < pts.size(); ++i) {
        const double b = pts.x[i], o = pts.z[i];
        ASSERT_NEAR(v[i], (1 - o) * b + o * reference_blend("screen", b, pts.y[i]), 2e-6) << i;
    }
    // Opacity is clamped to [0, 1].
    Points out;
    out.add(0.3f, 0.6f, -2.0f);
    out.add(0.3f, 0.6f, 5.0f);
    const auto w = eval_at(*p, out)[0];
    EXPECT_EQ(w[0], 0.3f);
    EXPECT_NEAR(w[1], reference_blend("screen", 0.3, 0.6), 1e-6);
}

TEST(Blend, FloatsBroadcastOverColours) {
    auto p =
        graph(R"("type": "blend", "background": [0.2, 0.4, 0.6], "foreground": "x", "mode": "multiply")");
    ASSERT_TRUE(p);
    ASSERT_EQ(p->outputs()[0].type, ValueType::Color);
    Points pts;
    pts.add(0.5f);
    const auto v = eval_at(*p, pts);
    EXPECT_FLOAT_EQ(v[0][0], 0.1f);
    EXPECT_FLOAT_EQ(v[1][0], 0.2f);
    EXPECT_FLOAT_EQ(v[2][0], 0.3f);
}

// ---------------------------------------------------------------------------------------

TEST(Levels, MapsBlackAndWhitePointsWithGamma) {
    auto p = graph(R"("type": "levels", "input": "x", "in_low": 0.2, "in_high": 0.8, "gamma": 2,)"
                   R"( "out_low": 0.1, "out_high": 0.9)");
    ASSERT_TRUE(p);
    const auto v = at_x(*p, {0.0f, 0.2f, 0.35f, 0.5f, 0.8f, 1.0f});
    const double expect[] = {0.1, 0.1, 0.1 + 0.8 * 0.5, 0.1 + 0.8 * std::sqrt(0.5), 0.9, 0.9};
    for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], expect[i], 1e-6) << i;
    auto identity = graph(R"("type": "levels", "input": "x")");
    auto inverted = graph(R"("type": "levels", "input": "x", "out_low": 1, "out_high": 0, "gamma": 0.5)");
    ASSERT_TRUE(identity && inverted);
    EXPECT_EQ(at_x(*identity, {0.0f, 0.3f, 0.7f}), (std::vector<float>{0.0f, 0.3f, 0.7f}));
    EXPECT_NEAR(at_x(*inverted, {0.5f})[0], 0.75f, 1e-6);  // 1 - 0.5^2
}

TEST(Levels, RejectsAnEmptyInputRange) {
    const auto d = test::compile_diags(R"({"texgraph": 1, "nodes": {
        "n": {"type": "levels", "input": 0.5, "in_low": 0.6, "in_high": 0.6}}, "outputs": {"out": "n"}})");
    ASSERT_TRUE(d.has_errors());
    EXPECT_NE(d.format().find("field 'in_high' must be greater than 'in_low'"), std::string::npos)
        << d.format();
}

TEST(Invert, IsOneMinusTheInput) {
    auto p = graph(R"("type": "invert", "input": [0.2, 0.5, 1])");
    auto f = graph(R"("type": "invert", "input": "x")");
    ASSERT_TRUE(p && f);
    const auto v = eval_at(*p, random_points(16, 0, 1, 2));
    EXPECT_FLOAT_EQ(v[0][0], 0.8f);
    EXPECT_FLOAT_EQ(v[1][0], 0.5f);
    EXPECT_FLOAT_EQ(v[2][0], 0.0f);
    EXPECT_EQ(at_x(*f, {0.25f, -1.0f}), (std::vector<float>{0.75f, 2.0f}));
}

// ---------------------------------------------------------------------------------------

TEST(HsvAdjust, WholeTurnsOfHueAreTheIdentity) {
    const Points pts = random_points(2000, -0.5f, 1.5f, 3);  // also values outside [0, 1]
    for (const char* hue : {"0", "1", "-2"}) {
        SCOPED_TRACE(hue);
        auto p = graph(std::string(R"("type": "hsv_adjust", "input": "xyz", "hue": )") + hue);
        ASSERT_TRUE(p);
        const auto v = eval_at(*p, pts);
        for (size_t i = 0; i < pts.size(); ++i) {
            ASSERT_NEAR(v[0][i], pts.x[i], 5e-6) << i;
            ASSERT_NEAR(v[1][i], pts.y[i], 5e-6) << i;
            ASSERT_NEAR(v[2][i], pts.z[i], 5e-6) << i;
        }
    }
}

TEST(HsvAdjust, SaturationZeroIsTheGreyOfTheValue) {
    auto p = graph(R"("type": "hsv_adjust", "input": "xyz", "saturation": 0, "value": 0.5)");
    ASSERT_TRUE(p);
    const Points pts = random_points(500, 0.0f, 1.0f, 4);
    const auto v = eval_at(*p, pts);
    for (size_t i = 0; i < pts.size(); ++i) {
        const float grey = 0.5f * std::max({pts.x[i], pts.y[i], pts.z[i]});
        for (int c = 0; c < 3; ++c) ASSERT_FLOAT_EQ(v[c][i], grey) << i;
    }
}

TEST(HsvAdjust, KnownHueShiftsAndSaturations) {
    struct Case {
        const char* fields;
        float r, g, b;
    };
    const Case cases[] = {
        {R"("input": [1, 0, 0], "hue": 0.333333333)", 0, 1, 0},
        {R"("input": [1, 0, 0], "hue": -0.333333333)", 0, 0, 1},
        {R"("input": [1, 0.5, 0], "hue": 0.5)", 0, 0.5f, 1},             // 30 to 210 degrees
        {R"("input": [1, 0.5, 0], "saturation": 0.5)", 1, 0.75f, 0.5f},  // HSV (30, 0.5, 1)
        {R"("input": [1, 0.75, 0.5], "saturation": 2)", 1, 0.5f, 0},     // back to full saturation
        {R"("input": [1, 0.75, 0.5], "saturation": 9)", 1, 0.5f, 0},     // and no further
        {R"("input": [0.8, 0.4, 0.2], "value": 0.5)", 0.4f, 0.2f, 0.1f},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.fields);
        auto p = graph(std::string(R"("type": "hsv_adjust", )") + c.fields);
        ASSERT_TRUE(p);
        const auto v = eval_at(*p, random_points(16, 0, 1, 5));
        EXPECT_NEAR(v[0][0], c.r, 1e-6);
        EXPECT_NEAR(v[1][0], c.g, 1e-6);
        EXPECT_NEAR(v[2][0], c.b, 1e-6);
    }
}

TEST(HsvAdjust, FollowsItsInputsPerPoint) {
    // A hue shift fed by a node: x turns of hue on pure red.
    auto p = graph(R"("type": "hsv_adjust", "input": [1, 0, 0], "hue": "x")");
    ASSERT_TRUE(p);
    Points pts;
    pts.add(0.0f);
    pts.add(1.0f / 6.0f);  // yellow
    pts.add(0.5f);         // cyan
    const auto v = eval_at(*p, pts);
    const float expect[3][3] = {{1, 0, 0}, {1, 1, 0}, {0, 1, 1}};
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(v[c][i], expect[i][c], 1e-6) << i << " " << c;
}

// ---------------------------------------------------------------------------------------

TEST(CombineSplit, RoundTrip) {
    const Points pts = random_points(300, -2.0f, 2.0f, 6);
    auto combined = graph(R"("type": "combine", "r": "x", "g": "y", "b": "z")");
    ASSERT_TRUE(combined);
    ASSERT_EQ(combined->outputs()[0].type, ValueType::Color);
    const auto c = eval_at(*combined, pts);
    EXPECT_EQ(c[0], pts.x);
    EXPECT_EQ(c[1], pts.y);
    EXPECT_EQ(c[2], pts.z);
    const std::vector<float>* axes[] = {&pts.x, &pts.y, &pts.z};
    const char* names[] = {"r", "g", "b"};
    for (int k = 0; k < 3; ++k) {
        auto s = graph(std::string(R"("type": "split", "input": "c", "channel": ")") + names[k] + "\"",
                       R"("c": {"type": "combine", "r": "x", "g": "y", "b": "z"},)");
        ASSERT_TRUE(s);
        ASSERT_EQ(s->outputs()[0].type, ValueType::Float);
        EXPECT_EQ(eval_at(*s, pts)[0], *axes[k]) << names[k];
    }
    auto back = graph(R"("type": "combine", "r": "sr", "g": "sg", "b": "sb")",
                      R"("sr": {"type": "split", "input": "xyz", "channel": "r"},
                         "sg": {"type": "split", "input": "xyz", "channel": "g"},
                         "sb": {"type": "split", "input": "xyz", "channel": "b"},)");
    ASSERT_TRUE(back);
    const auto b = eval_at(*back, pts);
    EXPECT_EQ(b[0], pts.x);
    EXPECT_EQ(b[1], pts.y);
    EXPECT_EQ(b[2], pts.z);
}

TEST(CombineSplit, LuminanceIsRec709) {
    auto p = graph(R"("type": "split", "input": "xyz", "channel": "luminance")");
    ASSERT_TRUE(p);
    const Points pts = random_points(100, 0.0f, 1.0f, 7);
    const auto v = eval_at(*p, pts)[0];
    for (size_t i = 0; i < pts.size(); ++i)
        EXPECT_NEAR(v[i], 0.2126 * pts.x[i] + 0.7152 * pts.y[i] + 0.0722 * pts.z[i], 1e-6);
}

// ---------------------------------------------------------------------------------------

TEST(Smoothstep, HermiteBetweenTheEdges) {
    auto p = graph(R"("type": "smoothstep", "input": "x", "edge0": 0.2, "edge1": 0.6)");
    auto reversed = graph(R"("type": "smoothstep", "input": "x", "edge0": 1, "edge1": 0)");
    auto step = graph(R"("type": "smoothstep", "input": "x", "edge0": 0.5, "edge1": 0.5)");
    ASSERT_TRUE(p && reversed && step);
    const auto v = at_x(*p, {0.0f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 1.0f});
    const double expect[] = {0, 0, 0.15625, 0.5, 0.84375, 1, 1};
    for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], expect[i], 1e-6) << i;
    EXPECT_NEAR(at_x(*reversed, {0.25f})[0], 1.0 - 0.15625, 1e-6);
    EXPECT_EQ(at_x(*step, {0.49f, 0.5f, 0.51f}), (std::vector<float>{0.0f, 1.0f, 1.0f}));
}

TEST(Smoothstep, EdgesCanBeNodes) {
    auto p = graph(R"("type": "smoothstep", "input": "x", "edge0": "y", "edge1": 1)");
    ASSERT_TRUE(p);
    Points pts;
    pts.add(0.5f, 0.0f);  // u = 0.5
    pts.add(0.5f, 0.5f);  // at edge0
    const auto v = eval_at(*p, pts)[0];
    EXPECT_NEAR(v[0], 0.5f, 1e-6);
    EXPECT_EQ(v[1], 0.0f);
}

TEST(Threshold, HardAndSoftSteps) {
    auto hard = graph(R"("type": "threshold", "input": "x")");
    auto soft = graph(R"("type": "threshold", "input": "x", "threshold": 0.5, "softness": 0.2)");
    auto colour = graph(R"("type": "threshold", "input": [0.2, 0.6, 0.9], "threshold": 0.5)");
    ASSERT_TRUE(hard && soft && colour);
    EXPECT_EQ(at_x(*hard, {0.0f, 0.49f, 0.5f, 0.51f, 3.0f}), (std::vector<float>{0, 0, 0, 1, 1}));
    const auto v = at_x(*soft, {0.3f, 0.4f, 0.45f, 0.5f, 0.55f, 0.6f, 0.9f});
    const double expect[] = {0, 0, 0.15625, 0.5, 0.84375, 1, 1};
    for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], expect[i], 1e-6) << i;
    const auto c = eval_at(*colour, random_points(16, 0, 1, 8));
    EXPECT_EQ(c[0][0], 0.0f);
    EXPECT_EQ(c[1][0], 1.0f);
    EXPECT_EQ(c[2][0], 1.0f);
}

}  // namespace
}  // namespace texgraph
