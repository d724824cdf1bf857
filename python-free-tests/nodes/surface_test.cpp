// Surface nodes against analytic heights: planes, slopes, sines and paraboloids.

#include <gtest/gtest.h>

#include <cmath>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// A non-tileable graph with nodes `nodes` (JSON members) and output "out" from node `out`.
std::string graph(const std::string& nodes, const std::string& out = "n") {
    return R"({"texgraph": 1, "tileable": false, "nodes": {
        "px": {"type": "position", "axis": "x"},
        "py": {"type": "position", "axis": "y"}, )" +
           nodes + R"(}, "outputs": {"out": ")" + out + R"("}})";
}

/// A paraboloid c ((u - 0.5)^2 + (v - 0.5)^2) as node "h".
std::string paraboloid(double c) {
    return R"("dx": {"type": "subtract", "a": "px", "b": 0.5}, "dy": {"type": "subtract", "a": "py", "b": 0.5},
        "dx2": {"type": "multiply", "a": "dx", "b": "dx"}, "dy2": {"type": "multiply", "a": "dy", "b": "dy"},
        "r2": {"type": "add", "a": "dx2", "b": "dy2"}, "h": {"type": "multiply", "a": "r2", "b": )" +
           std::to_string(c) + "}, ";
}

Image bake(const Program& p, int size) {
    BakeOptions o;
    o.width = size;
    o.height = size;
    return std::move(bake_2d(p, o).at(0).image);
}

/// The decoded unit normal of an encoded one.
std::array<float, 3> decode(const float* c) { return {2 * c[0] - 1, 2 * c[1] - 1, 2 * c[2] - 1}; }

std::array<float, 3> unit(float x, float y, float z) {
    const float l = std::sqrt(x * x + y * y + z * z);
    return {x / l, y / l, z / l};
}

TEST(NormalFromHeight, AFlatHeightGivesExactlyTheUpNormal) {
    // A folded constant and a computed constant (0 * u) take different paths.
    for (const char* h : {R"("h": {"type": "constant", "value": 0.3}, )",
                          R"("h": {"type": "multiply", "a": "px", "b": 0}, )"}) {
        for (const char* method : {"sobel", "central"}) {
            auto p = test::compile_ok(
                graph(std::string(h) + R"("n": {"type": "normal_from_height", "input": "h", "method": ")" +
                      method + "\"}"));
            ASSERT_TRUE(p);
            const Image img = bake(*p, 16);
            for (size_t i = 0; i < img.size(); i += 3) {
                ASSERT_EQ(img.data()[i], 0.5f);
                ASSERT_EQ(img.data()[i + 1], 0.5f);
                ASSERT_EQ(img.data()[i + 2], 1.0f);
            }
        }
    }
}

TEST(NormalFromHeight, ALinearSlopeGivesTheSlopesNormalInBothConventionsAndMethods) {
    // h = 0.3 u - 0.2 v, strength 2: slopes (0.6, -0.4) per texture unit, v down the image.
    const std::string h = R"("hu": {"type": "multiply", "a": "px", "b": 0.3},
        "hv": {"type": "multiply", "a": "py", "b": -0.2}, "h": {"type": "add", "a": "hu", "b": "hv"}, )";
    for (const char* method : {"sobel", "central"})
        for (const char* conv : {"opengl", "directx"}) {
            SCOPED_TRACE(std::string(method) + " " + conv);
            auto p =
                test::compile_ok(graph(h + R"("n": {"type": "normal_from_height", "input": "h", "strength": 2,
                "method": ")" + method +
                                       R"(", "convention": ")" + conv + "\"}"));
            ASSERT_TRUE(p);
            // OpenGL's y runs up the image: dh/dy = -dh/dv = 0.4, so n_y = -0.4; DirectX flips it.
            const float ny = std::string(conv) == "opengl" ? -0.4f : 0.4f;
            const auto want = unit(-0.6f, ny, 1.0f);
            const Image img = bake(*p, 32);
            for (int j = 0; j < 32; j += 5)
                for (int i = 0; i < 32; i += 3) {
                    const auto n = decode(img.pixel(i, j));
                    for (int k = 0; k < 3; ++k) ASSERT_NEAR(n[k], want[k], 2e-5f) << i << "," << j;
                }
        }
}

TEST(NormalFromHeight, ASineMatchesItsAnalyticDerivative) {
    // h = A sin(2 pi k u): dh/du = 2 pi k A cos(2 pi k u). At 256 pixels and one-texel steps the
    // differences are within 1 - sinc(2 pi k / 256) = 5e-4 (relative) of the derivative.
    const float A = 0.02f, k = 2;
    auto p = test::compile_ok(graph(
        R"("h0": {"type": "sine", "input": "px", "scale": 2}, "h": {"type": "multiply", "a": "h0", "b": 0.02},
        "n": {"type": "normal_from_height", "input": "h"})"));
    ASSERT_TRUE(p);
    const Image img = bake(*p, 256);
    float worst = 0;
    for (int i = 0; i < 256; ++i) {
        const float u = (i + 0.5f) / 256;
        const float slope = 2 * float(M_PI) * k * A * std::cos(2 * float(M_PI) * k * u);
        const auto want = unit(-slope, 0, 1);
        const auto n = decode(img.pixel(i, 100));
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(n[c] - want[c]));
    }
    EXPECT_LT(worst, 1e-3f);
}

TEST(NormalFromHeight, TheStepIsOneTexelOfTheBakeOrTheDistanceField) {
    // h = sin(2 pi k u) / (2 pi k): dh/du = cos(2 pi k u). Central differences at step d give
    // sinc(2 pi k d) cos(2 pi k u) exactly; with k d = 1/4 that is (2 / pi) cos(2 pi k u).
    auto slope_at = [](const std::string& extra, int k, int size, int i) {
        auto p = test::compile_ok(graph(
            R"("h0": {"type": "sine", "input": "px", "scale": )" + std::to_string(k) +
            R"(}, "h": {"type": "multiply", "a": "h0", "b": )" + std::to_string(1.0 / (2 * M_PI * k)) +
            R"(}, "n": {"type": "normal_from_height", "input": "h", "method": "central")" + extra + "}"));
        const Image img = bake(*p, size);
        const auto n = decode(img.pixel(i, 0));
        return -n[0] / n[2];
    };
    const double u = 1.5 / 16;
    // One texel of a 16-pixel bake with k = 4: k d = 1/4.
    EXPECT_NEAR(slope_at("", 4, 16, 1), 2 / M_PI * std::cos(2 * M_PI * 4 * u), 1e-5);
    // The same step from "distance" in a 64-pixel bake, with k = 1 at the same u.
    EXPECT_NEAR(slope_at(R"(, "distance": 0.25)", 1, 64, 5), 2 / M_PI * std::cos(2 * M_PI * (5.5 / 64)),
                1e-5);
    // Finer bakes converge on the derivative: resolution-independent slopes.
    EXPECT_NEAR(slope_at("", 1, 1024, 64), std::cos(2 * M_PI * 64.5 / 1024), 1e-4);
}

TEST(NormalFromHeight, AVolumeBakeStepsOneVoxelInXAndY) {
    // As the 2D test above: k = 4 and voxels 1/16 wide give (2 / pi) cos(2 pi k u).
    auto p = test::compile_ok(graph(R"("h0": {"type": "sine", "input": "px", "scale": 4},
        "h": {"type": "multiply", "a": "h0", "b": )" +
                                    std::to_string(1.0 / (8 * M_PI)) + R"(},
        "n": {"type": "normal_from_height", "input": "h", "method": "central"})"));
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = 16;
    o.height = 16;
    o.depth = 2;
    std::vector<BakedVolume> v;
    bake_3d(*p, o, v);
    for (int i = 0; i < 16; ++i) {
        const auto n = decode(v.at(0).volume.voxel(i, 5, 1));
        EXPECT_NEAR(-n[0] / n[2], 2 / M_PI * std::cos(2 * M_PI * 4 * (i + 0.5) / 16), 1e-5) << i;
    }
}

TEST(NormalFromHeight, TheTexelStretchesThroughATransform) {
    // The transform repeats the normal map twice (scale 0.5): its input sees u' = 2u - 0.5, so
    // one texel of a 16-pixel bake is 1/8 there, and with k = 2, k d = 1/4 again: the slope is
    // (2 / pi) cos(2 pi k u'). (With the bake's 1/16 unstretched it would be 0.90 cos.)
    auto p = test::compile_ok(graph(R"("h0": {"type": "sine", "input": "px", "scale": 2},
        "h": {"type": "multiply", "a": "h0", "b": )" +
                                    std::to_string(1.0 / (4 * M_PI)) + R"(},
        "m": {"type": "normal_from_height", "input": "h", "method": "central"},
        "n": {"type": "transform", "input": "m", "scale": 0.5})"));
    ASSERT_TRUE(p);
    const Image img = bake(*p, 16);
    for (int i = 0; i < 16; ++i) {
        const auto n = decode(img.pixel(i, 3));
        const double u2 = 2 * (i + 0.5) / 16 - 0.5;
        EXPECT_NEAR(-n[0] / n[2], 2 / M_PI * std::cos(2 * M_PI * 2 * u2), 1e-5) << i;
    }
}

TEST(Bump, AFlatBaseIsNormalFromHeightAndSlopesAdd) {
    const std::string h0 = R"("a0": {"type": "perlin", "frequency": 4, "seed": 1},
        "a": {"type": "multiply", "a": "a0", "b": 0.05},
        "b0": {"type": "perlin", "frequency": 9, "seed": 2},
        "b": {"type": "multiply", "a": "b0", "b": 0.02},
        "ab": {"type": "add", "a": "a", "b": "b"}, )";
    for (const char* conv : {"opengl", "directx"}) {
        SCOPED_TRACE(conv);
        const std::string c = std::string(R"(, "convention": ")") + conv + "\"";
        auto bumped =
            test::compile_ok(graph(h0 + R"("base": {"type": "normal_from_height", "input": "a")" + c +
                                   R"(}, "n": {"type": "bump", "height": "b", "normal": "base")" + c + "}"));
        auto direct =
            test::compile_ok(graph(h0 + R"("n": {"type": "normal_from_height", "input": "ab")" + c + "}"));
        auto flat = test::compile_ok(graph(h0 + R"("n": {"type": "bump", "height": "b")" + c + "}"));
        auto plain =
            test::compile_ok(graph(h0 + R"("n": {"type": "normal_from_height", "input": "b")" + c + "}"));
        ASSERT_TRUE(bumped && direct && flat && plain);
        const Image x = bake(*bumped, 48), y = bake(*direct, 48), f = bake(*flat, 48), g = bake(*plain, 48);
        for (size_t i = 0; i < x.size(); ++i) {
            ASSERT_NEAR(x.data()[i], y.data()[i], 2e-5f) << i;  // adding heights = adding slopes
            ASSERT_EQ(f.data()[i], g.data()[i]) << i;           // the default base is flat
        }
    }
}

TEST(Curvature, APlaneIsHalfAndAParaboloidFollowsItsLaplacian) {
    auto plane = test::compile_ok(graph(R"("h": {"type": "multiply", "a": "px", "b": 0.7},
        "n": {"type": "curvature", "input": "h"})"));
    ASSERT_TRUE(plane);
    const Image flat = bake(*plane, 32);
    for (size_t i = 0; i < flat.size(); ++i) ASSERT_NEAR(flat.data()[i], 0.5f, 1e-4f) << i;
    // h = c r^2 has laplacian 4c: 0.5 - 0.5 tanh(strength 4 c), below 0.5 in a bowl (concave),
    // above on a dome (convex).
    for (double c : {2.0, -2.0, 0.5}) {
        SCOPED_TRACE(c);
        auto p = test::compile_ok(
            graph(paraboloid(c) + R"("n": {"type": "curvature", "input": "h", "strength": 0.05})"));
        ASSERT_TRUE(p);
        const Image img = bake(*p, 64);
        const float want = static_cast<float>(0.5 - 0.5 * std::tanh(0.05 * 4 * c));
        for (int j = 8; j < 56; j += 7)
            for (int i = 8; i < 56; i += 5) ASSERT_NEAR(img.pixel(i, j)[0], want, 2e-3f) << i << "," << j;
        if (c > 0) {
            EXPECT_LT(want, 0.5f);
        }
        if (c < 0) {
            EXPECT_GT(want, 0.5f);
        }
    }
}

TEST(AmbientOcclusion, PlanesAreUnoccludedAndABowlIsDarkerAsDeep) {
    auto flat = test::compile_ok(graph(R"("h": {"type": "multiply", "a": "px", "b": 0},
        "n": {"type": "ambient_occlusion", "input": "h"})"));
    ASSERT_TRUE(flat);
    const Image f = bake(*flat, 16);
    for (size_t i = 0; i < f.size(); ++i) ASSERT_EQ(f.data()[i], 1.0f);
    // An evenly sloped plane: nothing rises above the tangent plane.
    auto slope = test::compile_ok(graph(R"("hu": {"type": "multiply", "a": "px", "b": 0.4},
        "hv": {"type": "multiply", "a": "py", "b": 0.3}, "h": {"type": "add", "a": "hu", "b": "hv"},
        "n": {"type": "ambient_occlusion", "input": "h"})"));
    ASSERT_TRUE(slope);
    const Image s = bake(*slope, 16);
    for (size_t i = 0; i < s.size(); ++i) ASSERT_NEAR(s.data()[i], 1.0f, 1e-4f);
    // At the bottom of the bowl h = c r^2 the horizon is highest at the radius R, in every
    // direction: sin^2 = (c R)^2 / ((c R)^2 + 1), so AO = 1 / (1 + (c R)^2).
    float previous = 1.0f;
    for (double c : {0.5, 2.0, 8.0}) {
        SCOPED_TRACE(c);
        auto p = test::compile_ok(
            graph(paraboloid(c) + R"("n": {"type": "ambient_occlusion", "input": "h", "radius": 0.25})"));
        ASSERT_TRUE(p);
        test::Points pts;
        pts.add(0.5f, 0.5f);
        const float ao = test::eval_channels(*p, pts, true)[0][0];
        EXPECT_NEAR(ao, 1.0 / (1.0 + (c * 0.25) * (c * 0.25)), 1e-5);
        EXPECT_LT(ao, previous);
        previous = ao;
    }
    // The top of a dome is unoccluded.
    auto dome =
        test::compile_ok(graph(paraboloid(-2) + R"("n": {"type": "ambient_occlusion", "input": "h"})"));
    test::Points top;
    top.add(0.5f, 0.5f);
    EXPECT_EQ(test::eval_channels(*dome, top, true)[0][0], 1.0f);
}

TEST(SurfaceNodes, TheirSamplesCountTowardsTheEvaluationBound) {
    // 513 height evaluations per point each: two in a row are 263169, over 4096.
    const std::string text = graph(R"("h": {"type": "perlin", "frequency": 4},
        "a": {"type": "ambient_occlusion", "input": "h", "directions": 16, "samples": 16},
        "n": {"type": "ambient_occlusion", "input": "a", "directions": 16, "samples": 16})");
    const Diagnostics d = test::compile_diags(text);
    EXPECT_TRUE(d.has_errors());
    EXPECT_NE(d.format().find("node 'h' (perlin): is evaluated 263169 times per point"), std::string::npos)
        << d.format();
    // One is fine.
    EXPECT_FALSE(test::compile_diags(graph(R"("h": {"type": "perlin", "frequency": 4},
        "n": {"type": "ambient_occlusion", "input": "h", "directions": 16, "samples": 16})"))
                     .has_errors());
}

}  // namespace
}  // namespace texgraph
