// The raster mode of the surface nodes (lib/nodes/surface_raster.cpp): the same results as
// the procedural mode within 1e-3 where the samples fall on texels (the same operator), close
// where they are interpolated, bit-identical regions, threads and tiles, and the height
// evaluated once per texel instead of once per sample.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "bake/bake.hpp"
#include "graph/stage.hpp"
#include "nodes/nodes.hpp"
#include "nodes/raster_bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// A height with detail down to the texel (fbm of perlin) and node "n" of `type` over it.
std::string surface_graph(const std::string& type, const std::string& fields, bool tileable = true) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") + R"(, "nodes": {
  "p": {"type": "perlin", "frequency": 6, "seed": 5},
  "h": {"type": "fbm", "input": "p", "octaves": 5},
  "n": {"type": ")" +
           type + R"(", "input": "h")" + fields + R"(}}, "outputs": {"out": "n"}})";
}

using raster_test::bake;
using raster_test::same_bits;

/// The largest difference between the two modes' bakes, over pixels at least `margin` from
/// the edge.
double mode_difference(const std::string& type, const std::string& fields, int w, int h, bool tileable = true,
                       int margin = 0) {
    auto a = test::compile_ok(surface_graph(type, fields, tileable));
    auto b = test::compile_ok(surface_graph(type, fields + R"(, "mode": "raster")", tileable));
    EXPECT_TRUE(a && b);
    if (!a || !b) return 1e9;
    EXPECT_FALSE(a->stage_plan());
    EXPECT_TRUE(b->stage_plan());
    const Image x = bake(*a, w, h), y = bake(*b, w, h);
    double worst = 0;
    for (int j = margin; j < h - margin; ++j)
        for (int i = margin; i < w - margin; ++i)
            for (int c = 0; c < x.channels(); ++c)
                worst = std::max(worst, static_cast<double>(std::fabs(x.pixel(i, j)[c] - y.pixel(i, j)[c])));
    return worst;
}

TEST(SurfaceRaster, NormalsMatchTheProceduralModeWithin1e3) {
    for (const char* method : {"sobel", "central"})
        for (const char* conv : {"opengl", "directx"}) {
            SCOPED_TRACE(std::string(method) + " " + conv);
            const std::string f = std::string(R"(, "strength": 0.05, "method": ")") + method +
                                  R"(", "convention": ")" + conv + "\"";
            EXPECT_LT(mode_difference("normal_from_height", f, 96, 96), 1e-3);
            // A step of three texels of the 128^2 bake.
            EXPECT_LT(mode_difference("normal_from_height", f + R"(, "distance": 0.0234375)", 128, 128),
                      1e-3);
        }
}

TEST(SurfaceRaster, CurvatureMatchesTheProceduralModeWithin1e3) {
    EXPECT_LT(mode_difference("curvature", R"(, "strength": 0.0002)", 96, 96), 1e-3);
    EXPECT_LT(mode_difference("curvature", R"(, "strength": 0.0004, "distance": 0.015625)", 128, 128), 1e-3);
}

TEST(SurfaceRaster, OcclusionMatchesTheProceduralModeWithin1e3OnTexels) {
    // Rays along u and v, out to 8 texels in 4 steps of 2: every sample on a texel.
    EXPECT_LT(
        mode_difference("ambient_occlusion",
                        R"(, "strength": 0.05, "radius": 0.0625, "directions": 2, "samples": 4)", 128, 128),
        1e-3);
    // Diagonal rays and steps between texels are interpolated: close, not the same operator.
    EXPECT_LT(mode_difference("ambient_occlusion", R"(, "strength": 0.05, "radius": 0.05)", 128, 128), 0.05);
}

TEST(SurfaceRaster, NotTileableAgreesAwayFromTheEdges) {
    // Past the edge the buffer repeats its edge texels, while the procedural mode evaluates
    // the height there: they agree where no sample leaves the domain.
    EXPECT_LT(mode_difference("normal_from_height", R"(, "strength": 0.05)", 64, 64, false, 2), 1e-3);
    EXPECT_LT(mode_difference("curvature", R"(, "strength": 0.0002)", 64, 64, false, 2), 1e-3);
}

TEST(SurfaceRaster, RegionsThreadsAndTilesAreBitIdentical) {
    for (const std::string& node : {std::string(R"("normal_from_height", "strength": 0.05)"),
                                    std::string(R"("curvature", "strength": 0.0002)"),
                                    std::string(R"("ambient_occlusion", "radius": 0.05, "strength": 0.05)")})
        for (const bool wrap : {true, false}) {
            SCOPED_TRACE(node);
            const std::string text = std::string(R"({"texgraph": 1, "tileable": )") +
                                     (wrap ? "true" : "false") +
                                     R"(, "nodes": {"p": {"type": "perlin", "frequency": 6, "seed": 5},
                "n": {"type": )" + node +
                                     R"(, "input": "p", "mode": "raster"}}, "outputs": {"out": "n"}})";
            auto p = test::compile_ok(text);
            ASSERT_TRUE(p);
            const int W = 90, H = 70;
            const Image whole = bake(*p, W, H, 1);
            EXPECT_TRUE(same_bits(whole, bake(*p, W, H, 3, 13)));
            for (const std::array<int, 4> r :
                 {std::array<int, 4>{0, 0, 30, 20}, {41, 33, 90, 70}, {88, 0, 90, 70}}) {
                const Image part = bake(*p, W, H, 2, 64, kMaxBlock, r);
                Image crop = Image::uninitialized(r[2] - r[0], r[3] - r[1], whole.channels());
                for (int y = r[1]; y < r[3]; ++y)
                    for (int x = r[0]; x < r[2]; ++x)
                        for (int c = 0; c < whole.channels(); ++c)
                            crop.pixel(x - r[0], y - r[1])[c] = whole.pixel(x, y)[c];
                EXPECT_TRUE(same_bits(part, crop)) << r[0] << "," << r[1];
            }
        }
}

TEST(SurfaceRaster, TheHeightIsEvaluatedOncePerTexel) {
    // The compiler's bound on evaluations per point: 1 + 2 * 16 * 16 height evaluations per
    // point procedurally, one in the raster mode.
    const std::string f = R"(, "directions": 16, "samples": 16)";
    CompileOptions tight;
    tight.max_evaluations_per_point = 100;
    for (const bool raster : {false, true}) {
        Diagnostics d("g.json");
        auto p = compile_text(surface_graph("ambient_occlusion", f + (raster ? R"(, "mode": "raster")" : "")),
                              "g.json", builtin_nodes(), d, tight);
        EXPECT_EQ(p != nullptr, raster) << d.format();
    }
}

}  // namespace
}  // namespace texgraph
