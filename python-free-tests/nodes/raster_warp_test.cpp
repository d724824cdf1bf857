// The warp family of the filters (lib/nodes/raster_warp.cpp) and blur's radius_map: values
// against references computed here from the analytic inputs (bands, whose values and
// gradients are known in closed form), tiling, and region, thread, tile and block splits
// bit-identical to one-piece bakes.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "graph/stage.hpp"
#include "nodes/raster_bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

using raster_test::bake;
using raster_test::same_bits;

/// A graph of `nodes` (JSON members) with output "out" = node `output`.
std::string graph(const std::string& nodes, const std::string& output, bool tileable = true) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {)" + nodes + R"(}, "outputs": {"out": ")" + output + R"("}})";
}

/// The bands node with these wave counts: 0.5 + 0.5 sin(2 pi (wu u + wv v)).
std::string bands(const std::string& id, int wu, int wv) {
    return "\"" + id + R"(": {"type": "bands", "waves": [)" + std::to_string(wu) + ", " + std::to_string(wv) +
           ", 0]}";
}
double bands_at(int wu, int wv, double u, double v) {
    return 0.5 + 0.5 * std::sin(2 * M_PI * (wu * u + wv * v));
}
std::array<double, 2> bands_gradient(int wu, int wv, double u, double v) {
    const double c = M_PI * std::cos(2 * M_PI * (wu * u + wv * v));
    return {c * wu, c * wv};
}

// The slope: bands [1, 0] + bands [0, 2], so that paths bend; the input: bands [3, 2].
const std::string kSlopeNodes = bands("su", 1, 0) + ", " + bands("sv", 0, 2) + R"(,
  "slope": {"type": "add", "a": "su", "b": "sv"}, )" +
                                bands("in", 3, 2);

std::array<double, 2> slope_gradient(double u, double v) {
    const auto a = bands_gradient(1, 0, u, v), b = bands_gradient(0, 2, u, v);
    return {a[0] + b[0], a[1] + b[1]};
}

/// The slope blur of the analytic input along the path of the analytic gradient, stepped as
/// the node's description says: `samples` steps of intensity / samples along the gradient,
/// divided by its length where that is over 1.
double slope_reference(double u, double v, double intensity, int samples, const std::string& mode) {
    double acc = bands_at(3, 2, u, v);
    const double step = intensity / samples;
    for (int s = 0; s < samples; ++s) {
        const auto g = slope_gradient(u, v);
        const double len = std::hypot(g[0], g[1]);
        const double f = len > 1 ? step / len : step;
        u += f * g[0];
        v += f * g[1];
        const double x = bands_at(3, 2, u, v);
        acc = mode == "blur" ? acc + x : mode == "min" ? std::min(acc, x) : std::max(acc, x);
    }
    return mode == "blur" ? acc / (samples + 1) : acc;
}

TEST(RasterSlopeBlur, MatchesThePathOfTheAnalyticGradient) {
    // 128^2: the node differentiates the slope and samples both maps bilinearly, within 1e-2 of
    // the analytic path (bands in [0, 1]: the bilinear error of the input is about 2e-3).
    const int N = 128;
    for (const std::string mode : {"blur", "min", "max"})
        for (const double intensity : {0.06, -0.04}) {
            SCOPED_TRACE(mode + " " + std::to_string(intensity));
            auto p = test::compile_ok(graph(kSlopeNodes + R"(,
  "r": {"type": "slope_blur", "input": "in", "slope": "slope", "samples": 6, "intensity": )" +
                                                std::to_string(intensity) + ", \"mode\": \"" + mode + "\"}",
                                            "r"));
            ASSERT_TRUE(p);
            const Image out = bake(*p, N, N);
            double worst = 0, moved = 0;
            for (int y = 0; y < N; ++y)
                for (int x = 0; x < N; ++x) {
                    const double u = (x + 0.5) / N, v = (y + 0.5) / N;
                    const double ref = slope_reference(u, v, intensity, 6, mode);
                    worst = std::max(worst, std::fabs(ref - out.pixel(x, y)[0]));
                    moved = std::max(moved, std::fabs(ref - bands_at(3, 2, u, v)));
                }
            EXPECT_LT(worst, 1e-2);
            EXPECT_GT(moved, 0.2);  // the smear is no identity
        }
}

TEST(RasterSlopeBlur, TilesAcrossTheSeam) {
    // Tileable noises in, the columns and rows either side of the seam differ no more than
    // neighbouring ones inside.
    auto p = test::compile_ok(graph(R"(
  "n": {"type": "perlin", "frequency": 8, "seed": 2},
  "s": {"type": "perlin", "frequency": 4, "seed": 5},
  "r": {"type": "slope_blur", "input": "n", "slope": "s", "intensity": 0.1, "samples": 8})",
                                    "r"));
    ASSERT_TRUE(p);
    const int N = 96;
    const Image img = bake(*p, N, N);
    double seam = 0, inside = 0;
    for (int y = 0; y < N; ++y) {
        seam = std::max(seam, static_cast<double>(std::fabs(img.pixel(0, y)[0] - img.pixel(N - 1, y)[0])));
        seam = std::max(seam, static_cast<double>(std::fabs(img.pixel(y, 0)[0] - img.pixel(y, N - 1)[0])));
        inside = std::max(inside, static_cast<double>(std::fabs(img.pixel(1, y)[0] - img.pixel(0, y)[0])));
        inside = std::max(inside, static_cast<double>(std::fabs(img.pixel(y, 1)[0] - img.pixel(y, 0)[0])));
    }
    EXPECT_LT(seam, 1.5 * inside + 1e-6);
}

TEST(RasterWarp, IsTheInputAtTheGradientDisplacedPoint) {
    // warp: input(p + strength * grad(intensity)(p)); the gradient by central differences a
    // texel apart (at 128^2 about 0.2% under the analytic one, whose magnitude reaches 7) and
    // sampled bilinearly from the stage; the input's slope reaches 11, so at strength 0.02
    // the value may be off by 0.02 * 7 * 0.002 * 11 = 3e-3: within 4e-3 of bands in [0, 1].
    const int N = 128;
    for (const double strength : {0.01, -0.02}) {
        auto p = test::compile_ok(graph(bands("i", 2, 1) + ", " + bands("in", 3, 2) + R"(,
  "r": {"type": "warp", "input": "in", "intensity": "i", "strength": )" +
                                            std::to_string(strength) + "}",
                                        "r"));
        ASSERT_TRUE(p);
        const Image out = bake(*p, N, N);
        double worst = 0, moved = 0;
        for (int y = 0; y < N; ++y)
            for (int x = 0; x < N; ++x) {
                const double u = (x + 0.5) / N, v = (y + 0.5) / N;
                const auto g = bands_gradient(2, 1, u, v);
                const double ref = bands_at(3, 2, u + strength * g[0], v + strength * g[1]);
                worst = std::max(worst, std::fabs(ref - out.pixel(x, y)[0]));
                moved = std::max(moved, std::fabs(ref - bands_at(3, 2, u, v)));
            }
        EXPECT_LT(worst, 4e-3) << strength;
        EXPECT_GT(moved, 0.2) << strength;
    }
}

TEST(RasterWarp, DirectionalWarpMovesAlongTheAngle) {
    // Point-wise: input(p + intensity(p) (cos angle(p), sin angle(p))), to float precision.
    auto p =
        test::compile_ok(graph(bands("a", 1, 1) + ", " + bands("i", 0, 1) + ", " + bands("in", 3, 2) + R"(,
  "deg": {"type": "multiply", "a": "a", "b": 360},
  "amt": {"type": "multiply", "a": "i", "b": 0.05},
  "r": {"type": "directional_warp", "input": "in", "angle": "deg", "intensity": "amt"})",
                               "r"));
    ASSERT_TRUE(p);
    EXPECT_EQ(p->stage_plan(), nullptr);  // no buffer
    const int N = 64;
    const Image out = bake(*p, N, N);
    double worst = 0;
    for (int y = 0; y < N; ++y)
        for (int x = 0; x < N; ++x) {
            const double u = (x + 0.5) / N, v = (y + 0.5) / N;
            const double a = 2 * M_PI * bands_at(1, 1, u, v), d = 0.05 * bands_at(0, 1, u, v);
            const double ref = bands_at(3, 2, u + d * std::cos(a), v + d * std::sin(a));
            worst = std::max(worst, std::fabs(ref - out.pixel(x, y)[0]));
        }
    EXPECT_LT(worst, 1e-4);
}

/// Per texel, the true Gaussian of `in` (W x H, wrapping) of standard deviation
/// radius * map * W texels, summed directly.
std::vector<double> varying_gauss(const Image& in, const Image& map, double radius) {
    const int W = in.width(), H = in.height();
    std::vector<double> out(static_cast<size_t>(W) * H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double sigma = radius * std::clamp(static_cast<double>(map.pixel(x, y)[0]), 0.0, 1.0) * W;
            if (sigma < 1e-3) {
                out[static_cast<size_t>(y) * W + x] = in.pixel(x, y)[0];
                continue;
            }
            const int reach = static_cast<int>(std::ceil(5 * sigma));
            double s = 0, ws = 0;
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx) {
                    const double w = std::exp(-0.5 * (dx * dx + dy * dy) / (sigma * sigma));
                    s += w * in.pixel(((x + dx) % W + W) % W, ((y + dy) % H + H) % H)[0];
                    ws += w;
                }
            out[static_cast<size_t>(y) * W + x] = s / ws;
        }
    return out;
}

TEST(RasterBlur, RadiusMapMatchesThePerTexelGaussian) {
    const std::string nodes = R"(
  "src": {"type": "perlin", "frequency": 4, "seed": 3}, )" +
                              bands("m", 1, 0);
    auto src = test::compile_ok(graph(nodes, "src"));
    auto map = test::compile_ok(graph(nodes, "m"));
    auto p = test::compile_ok(
        graph(nodes + R"(, "r": {"type": "blur", "input": "src", "radius": 0.03, "radius_map": "m"})", "r"));
    ASSERT_TRUE(src && map && p);
    const int N = 96;
    const Image in = bake(*src, N, N), m = bake(*map, N, N), out = bake(*p, N, N);
    const std::vector<double> ref = varying_gauss(in, m, 0.03);
    double worst = 0, spread = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
        worst = std::max(worst, std::fabs(ref[i] - out.data()[i]));
        spread = std::max(spread, std::fabs(ref[i] - in.data()[i]));
    }
    // Blends of box-approximated Gaussians at 0, 1/4 ... 1 of 2.9 texels against the true
    // Gaussian at each texel's own radius: within 2.5e-2 of a noise in [-1, 1].
    EXPECT_LT(worst, 2.5e-2);
    EXPECT_GT(spread, 0.05);
}

TEST(RasterBlur, ConstantRadiusMapScalesTheRadius) {
    const std::string src = R"("src": {"type": "perlin", "frequency": 4, "seed": 3}, )";
    auto plain =
        test::compile_ok(graph(src + R"("r": {"type": "blur", "input": "src", "radius": 0.04})", "r"));
    auto one = test::compile_ok(
        graph(src + R"("r": {"type": "blur", "input": "src", "radius": 0.04, "radius_map": 1})", "r"));
    auto half =
        test::compile_ok(graph(src + R"("r": {"type": "blur", "input": "src", "radius": 0.02})", "r"));
    auto scaled = test::compile_ok(
        graph(src + R"("r": {"type": "blur", "input": "src", "radius": 0.04, "radius_map": 0.5})", "r"));
    ASSERT_TRUE(plain && one && half && scaled);
    EXPECT_TRUE(same_bits(bake(*plain, 48, 40), bake(*one, 48, 40)));
    EXPECT_TRUE(same_bits(bake(*half, 48, 40), bake(*scaled, 48, 40)));
    EXPECT_FALSE(same_bits(bake(*plain, 48, 40), bake(*half, 48, 40)));
}

/// slope_blur, warp (with a blur under its input, read at displaced points), directional_warp
/// and a non-uniform blur, chained.
std::string chain(bool tileable) {
    return graph(R"(
  "n": {"type": "perlin", "frequency": 6, "seed": 3},
  "s": {"type": "perlin", "frequency": 3, "seed": 8},
  "sb": {"type": "slope_blur", "input": "n", "slope": "s", "intensity": 0.08, "samples": 5},
  "bl": {"type": "blur", "input": "sb", "radius": 0.02},
  "w": {"type": "warp", "input": "bl", "intensity": "s", "strength": 0.01},
  "mp": {"type": "abs", "input": "s"},
  "nb": {"type": "blur", "input": "w", "radius": 0.03, "radius_map": "mp"},
  "dw": {"type": "directional_warp", "input": "nb", "angle": 40, "intensity": "mp"},
  "o": {"type": "slope_blur", "input": "dw", "slope": "n", "intensity": -0.03, "samples": 3, "mode": "max"})",
                 "o", tileable);
}

TEST(RasterWarpStages, RegionsAreBitIdenticalToTheWholeBake) {
    for (const bool wrap : {true, false}) {
        SCOPED_TRACE(wrap ? "tileable" : "not tileable");
        auto p = test::compile_ok(chain(wrap));
        ASSERT_TRUE(p);
        const int W = 96, H = 80;
        const Image whole = bake(*p, W, H);
        for (const std::array<int, 4> r :
             {std::array<int, 4>{0, 0, 40, 30}, {40, 30, 96, 80}, {7, 61, 53, 80}, {90, 0, 96, 5}}) {
            const Image part = bake(*p, W, H, 2, 64, kMaxBlock, r);
            Image crop = Image::uninitialized(r[2] - r[0], r[3] - r[1], 1);
            for (int y = r[1]; y < r[3]; ++y)
                for (int x = r[0]; x < r[2]; ++x) crop.pixel(x - r[0], y - r[1])[0] = whole.pixel(x, y)[0];
            EXPECT_TRUE(same_bits(part, crop)) << r[0] << "," << r[1] << "," << r[2] << "," << r[3];
        }
    }
}

TEST(RasterWarpStages, BitIdenticalAcrossThreadsTilesAndBlocks) {
    auto p = test::compile_ok(chain(true));
    ASSERT_TRUE(p);
    const Image a = bake(*p, 72, 56, 1, 64, kMaxBlock);
    EXPECT_TRUE(same_bits(a, bake(*p, 72, 56, 2, 7, 16)));
    EXPECT_TRUE(same_bits(a, bake(*p, 72, 56, 3, 13, 48)));
}

TEST(RasterWarpStages, WarpsBufferIsTheDisplacementAndCountsInTheEstimate) {
    // warp's stage holds two planes (the displacement) over the region grown by a texel.
    auto p = test::compile_ok(graph(R"(
  "n": {"type": "perlin", "frequency": 6, "seed": 3},
  "w": {"type": "warp", "input": "n", "intensity": "n"})",
                                    "w"));
    ASSERT_TRUE(p);
    const StageGrid g = image_grid(*p, 64, 64);
    InputRef src;
    src.node = static_cast<int>(p->nodes().size()) - 1;
    for (size_t i = 0; i < p->nodes().size(); ++i)
        if (p->nodes()[i].id == "w") src.node = static_cast<int>(i);
    const auto needs = plan_stages(*p, g, TexelBox{{8, 8, 0}, {24, 24, 1}}, {src});
    ASSERT_EQ(needs.size(), 1u);
    EXPECT_EQ(needs[0].out, (TexelBox{{7, 7, 0}, {25, 25, 1}}));  // the bilinear lookups' texels
    EXPECT_EQ(needs[0].inputs.at(0), (TexelBox{{6, 6, 0}, {26, 26, 1}}));
    EXPECT_EQ(needs[0].bytes, (18u * 18u * 2u + 20u * 20u) * sizeof(float));
}

TEST(RasterWarpStages, VolumeSlabsAreBitIdenticalToTheWholeVolume) {
    // In 3D bakes slope_blur and warp run in each slice (z is a stage axis they do not move along).
    for (const bool tileable : {false, true}) {
        auto p = test::compile_ok(chain(tileable));
        ASSERT_TRUE(p);
        const int N = 20;
        VolumeBakeOptions o;
        o.width = o.height = o.depth = N;
        o.threads = 2;
        std::vector<BakedVolume> whole;
        bake_3d(*p, o, whole);
        raster_test::expect_slabs_match(*p, o, whole, 7);
    }
}

TEST(RasterWarpGraph, SlopeAndIntensityMustBeFloats) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "n": {"type": "perlin"},
  "c": {"type": "ramp", "input": "n"},
  "r": {"type": "slope_blur", "input": "n", "slope": "c"},
  "w": {"type": "warp", "input": "r", "intensity": "c"}}, "outputs": {"out": "w"}})";
    const Diagnostics d = test::compile_diags(text, "g.json");
    const std::string all = d.format();
    // Located at the connection's value: the first "c"} is the slope's, the second the intensity's.
    EXPECT_NE(all.find("g.json:" + test::at(text, "\"c\"}", 0) +
                       ": error: node 'r' (slope_blur): field 'slope' expects a float, but node 'c' (ramp) "
                       "gives a color"),
              std::string::npos)
        << all;
    EXPECT_NE(
        all.find("g.json:" + test::at(text, "\"c\"}", 1) +
                 ": error: node 'w' (warp): field 'intensity' expects a float, but node 'c' (ramp) gives a "
                 "color"),
        std::string::npos)
        << all;
}

}  // namespace
}  // namespace texgraph
