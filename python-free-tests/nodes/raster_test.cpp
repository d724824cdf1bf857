// Raster nodes (lib/nodes/raster.cpp) and the stage machinery (lib/graph/stage.*): values
// against brute-force references written here, wrapping, region and slab bakes bit-identical
// to one-piece bakes, determinism across threads, tiles and blocks, resolution independence,
// and the memory limit's located error.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <filesystem>

#include "bake/bake.hpp"
#include "graph/stage.hpp"
#include "nodes/nodes.hpp"
#include "nodes/raster_bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// A graph whose output "out" is `expr` (node "r", fields `fields`) of `source`, where
/// source is node "src" (a perlin noise) unless given; `extra` adds nodes.
std::string graph(const std::string& type, const std::string& fields, bool tileable = true,
                  const std::string& extra = "", const std::string& output = "r") {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {
  "src": {"type": "perlin", "frequency": 4, "seed": 3},
  "r": {"type": ")" +
           type + R"(", "input": "src")" + fields + "}" + extra + R"(},
  "outputs": {"out": ")" +
           output + R"("}})";
}

/// The noise alone, as a W x H grid (the reference's input).
std::string source_graph(bool tileable = true) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {"src": {"type": "perlin", "frequency": 4, "seed": 3}}, "outputs": {"out": "src"}})";
}

using raster_test::bake;
using raster_test::same_bits;

/// Index i of n, wrapped or clamped.
int index(int i, int n, bool wrap) { return wrap ? ((i % n) + n) % n : std::clamp(i, 0, n - 1); }

/// The three box radii for a Gaussian of standard deviation sigma texels (as the spec of
/// the blur node says: widths w and w + 2 matching the variance).
std::array<int, 3> radii(double sigma) {
    const double ideal = std::sqrt(12.0 * sigma * sigma / 3 + 1.0);
    int wl = static_cast<int>(std::floor(ideal));
    if (wl % 2 == 0) --wl;
    wl = std::max(wl, 1);
    const int m =
        std::clamp(static_cast<int>(std::lround((12.0 * sigma * sigma - 3.0 * wl * wl - 12.0 * wl - 9.0) /
                                                (-4.0 * wl - 4.0))),
                   0, 3);
    std::array<int, 3> r{};
    for (int i = 0; i < 3; ++i) r[i] = ((i < m ? wl : wl + 2) - 1) / 2;
    return r;
}

using Grid = std::vector<double>;  // W x H, x fastest

Grid to_grid(const Image& img) { return Grid(img.data(), img.data() + img.size()); }

/// Three box filters over a line, summed directly: wrapping, or over the line extended by
/// repeating its ends (so that the blur near an edge is that of the extended input).
std::vector<double> blur_line(const std::vector<double>& line, double sigma, bool wrap) {
    const auto rs = radii(sigma);
    const int n = static_cast<int>(line.size()), margin = rs[0] + rs[1] + rs[2];
    const int m = wrap ? 0 : margin;
    std::vector<double> a(static_cast<size_t>(n + 2 * m));
    for (int i = 0; i < n + 2 * m; ++i)
        a[static_cast<size_t>(i)] = line[static_cast<size_t>(index(i - m, n, false))];
    for (int r : rs) {
        std::vector<double> b(a.size());
        const int len = static_cast<int>(a.size());
        for (int i = 0; i < len; ++i) {
            double s = 0;
            for (int d = -r; d <= r; ++d)
                s += a[static_cast<size_t>(wrap ? index(i + d, len, true) : std::clamp(i + d, 0, len - 1))];
            b[static_cast<size_t>(i)] = s / (2 * r + 1);
        }
        a = b;
    }
    return std::vector<double>(a.begin() + m, a.begin() + m + n);
}

/// blur_line along each axis of a W x H x D grid (x fastest), sigma texels per unit times n.
Grid box_reference_3d(Grid g, int W, int H, int D, double radius, bool wrap) {
    const int n[3] = {W, H, D};
    const size_t stride[3] = {1, static_cast<size_t>(W), static_cast<size_t>(W) * H};
    for (int axis = 0; axis < (D > 1 ? 3 : 2); ++axis) {
        for (size_t base = 0; base < g.size(); ++base) {
            if ((base / stride[axis]) % n[axis] != 0) continue;  // the first texel of each line
            std::vector<double> line(static_cast<size_t>(n[axis]));
            for (int i = 0; i < n[axis]; ++i) line[static_cast<size_t>(i)] = g[base + i * stride[axis]];
            line = blur_line(line, radius * n[axis], wrap);
            for (int i = 0; i < n[axis]; ++i) g[base + i * stride[axis]] = line[static_cast<size_t>(i)];
        }
    }
    return g;
}

Grid box_reference(const Grid& in, int W, int H, double radius, bool wrap) {
    return box_reference_3d(in, W, H, 1, radius, wrap);
}

/// The true Gaussian (standard deviation radius * n texels per axis), summed directly.
Grid gauss_reference(const Grid& in, int W, int H, double radius, bool wrap) {
    Grid a = in;
    for (int axis = 0; axis < 2; ++axis) {
        const int n = axis == 0 ? W : H;
        const double sigma = radius * n;
        const int reach = static_cast<int>(std::ceil(5 * sigma));
        Grid b(a.size());
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double s = 0, ws = 0;
                for (int d = -reach; d <= reach; ++d) {
                    const double w = std::exp(-0.5 * d * d / (sigma * sigma));
                    s += w * (axis == 0 ? a[static_cast<size_t>(y) * W + index(x + d, W, wrap)]
                                        : a[static_cast<size_t>(index(y + d, H, wrap)) * W + x]);
                    ws += w;
                }
                b[static_cast<size_t>(y) * W + x] = s / ws;
            }
        a = b;
    }
    return a;
}

double max_diff(const Image& img, const Grid& ref) {
    double m = 0;
    for (size_t i = 0; i < ref.size(); ++i) m = std::max(m, std::fabs(img.data()[i] - ref[i]));
    return m;
}

TEST(RasterStages, PointWiseGraphsHaveNoStagePlan) {
    auto p = test::compile_ok(source_graph());
    ASSERT_TRUE(p);
    EXPECT_EQ(p->stage_plan(), nullptr);
    auto q = test::compile_ok(graph("blur", R"(, "radius": 0.02)"));
    ASSERT_TRUE(q);
    ASSERT_NE(q->stage_plan(), nullptr);
    EXPECT_EQ(q->stage_plan()->stages.size(), 1u);
}

TEST(RasterBlur, MatchesBoxReferenceAndGaussianWrapping) {
    const int W = 64, H = 48;
    for (const bool wrap : {true, false}) {
        SCOPED_TRACE(wrap ? "tileable" : "not tileable");
        auto src = test::compile_ok(source_graph(wrap));
        auto p = test::compile_ok(graph("blur", R"(, "radius": 0.04)", wrap));
        ASSERT_TRUE(src && p);
        const Grid in = to_grid(bake(*src, W, H));
        const Image out = bake(*p, W, H);
        EXPECT_LT(max_diff(out, box_reference(in, W, H, 0.04, wrap)), 2e-6);
        // Three boxes of whole texels approximate the Gaussian: at 2 to 2.6 texels within 1.5e-2
        // of a noise in [-1, 1] (their standard deviation is up to 5% off, and their response
        // falls faster past the Gaussian's).
        EXPECT_LT(max_diff(out, gauss_reference(in, W, H, 0.04, wrap)), 1.5e-2);
    }
}

TEST(RasterBlur, HighPassAndSharpenAreBuiltOnTheBlur) {
    for (const bool wrap : {true, false}) {
        auto src = test::compile_ok(source_graph(wrap));
        auto blur = test::compile_ok(graph("blur", R"(, "radius": 0.03)", wrap));
        auto hp = test::compile_ok(graph("high_pass", R"(, "radius": 0.03)", wrap));
        auto sh = test::compile_ok(graph("sharpen", R"(, "radius": 0.03, "amount": 2)", wrap));
        ASSERT_TRUE(src && blur && hp && sh);
        const Image x = bake(*src, 40, 40), b = bake(*blur, 40, 40), h = bake(*hp, 40, 40),
                    s = bake(*sh, 40, 40);
        for (size_t i = 0; i < x.size(); ++i) {
            EXPECT_FLOAT_EQ(h.data()[i], x.data()[i] - b.data()[i] + 0.5f);
            EXPECT_FLOAT_EQ(s.data()[i], x.data()[i] + 2.0f * (x.data()[i] - b.data()[i]));
        }
    }
}

TEST(RasterBlur, DirectionalBlurIsTheMeanAlongItsSegment) {
    const int W = 48, H = 40;
    for (const bool wrap : {true, false}) {
        auto src = test::compile_ok(source_graph(wrap));
        auto p = test::compile_ok(graph("directional_blur", R"(, "angle": 30, "length": 0.2)", wrap));
        ASSERT_TRUE(src && p);
        const Grid in = to_grid(bake(*src, W, H));
        auto at = [&](int i, int j) {
            return in[static_cast<size_t>(index(j, H, wrap)) * W + index(i, W, wrap)];
        };
        const double dx = 0.1 * std::cos(M_PI / 6) * W, dy = 0.1 * std::sin(M_PI / 6) * H;
        const int n = static_cast<int>(std::ceil(2 * std::hypot(dx, dy))) + 1;
        const Image out = bake(*p, W, H);
        double worst = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double sum = 0;
                for (int s = 0; s < n; ++s) {
                    const double t = 2.0 * s / (n - 1) - 1, px = x + t * dx, py = y + t * dy;
                    const int i = static_cast<int>(std::floor(px)), j = static_cast<int>(std::floor(py));
                    const double u = px - i, v = py - j;
                    sum += (1 - v) * ((1 - u) * at(i, j) + u * at(i + 1, j)) +
                           v * ((1 - u) * at(i, j + 1) + u * at(i + 1, j + 1));
                }
                worst = std::max(worst, std::fabs(sum / n - out.pixel(x, y)[0]));
            }
        EXPECT_LT(worst, 1e-5);
    }
}

TEST(RasterBlur, BlursColoursPerChannel) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "src": {"type": "perlin", "frequency": 4, "seed": 3},
  "col": {"type": "ramp", "input": "src"},
  "r": {"type": "blur", "input": "col", "radius": 0.03}}, "outputs": {"out": "r"}})";
    auto p = test::compile_ok(text);
    ASSERT_TRUE(p);
    const Image out = bake(*p, 32, 32);
    EXPECT_EQ(out.channels(), 3);
    for (size_t i = 0; i < out.size(); ++i) EXPECT_TRUE(std::isfinite(out.data()[i]));
}

TEST(RasterBlur, TilesAcrossTheSeam) {
    // A blur of a tileable noise tiles: the columns either side of the seam differ no more
    // than neighbouring columns inside.
    auto p = test::compile_ok(graph("blur", R"(, "radius": 0.05)"));
    ASSERT_TRUE(p);
    const int N = 64;
    const Image img = bake(*p, N, N);
    double seam = 0, inside = 0;
    for (int y = 0; y < N; ++y) {
        seam = std::max(seam, static_cast<double>(std::fabs(img.pixel(0, y)[0] - img.pixel(N - 1, y)[0])));
        inside = std::max(inside, static_cast<double>(std::fabs(img.pixel(1, y)[0] - img.pixel(0, y)[0])));
        seam = std::max(seam, static_cast<double>(std::fabs(img.pixel(y, 0)[0] - img.pixel(y, N - 1)[0])));
    }
    EXPECT_LT(seam, 2.5 * inside + 1e-6);
}

TEST(RasterBlur, SameLookAt512And2048) {
    // 2048^2 box-downsampled by 4 against 512^2: a blur in uv units looks the same at every
    // size (tolerance 2e-3 of a noise in [-1, 1], the difference of their samplings).
    auto p = test::compile_ok(graph("blur", R"(, "radius": 0.02)"));
    ASSERT_TRUE(p);
    const Image small = bake(*p, 512, 512), big = bake(*p, 2048, 2048);
    double worst = 0;
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x) {
            double s = 0;
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) s += big.pixel(4 * x + i, 4 * y + j)[0];
            worst = std::max(worst, std::fabs(s / 16 - small.pixel(x, y)[0]));
        }
    EXPECT_LT(worst, 2e-3);
}

/// Chains of raster nodes with point-wise nodes between (regions grown by halos), or with
/// global nodes and a node that moves coordinates in front of a stage (whole domains).
std::string chain_graph(bool tileable, bool global) {
    std::string nodes = R"(
  "src": {"type": "perlin", "frequency": 4, "seed": 3},
  "b": {"type": "blur", "input": "src", "radius": 0.03},
  "k": {"type": "multiply", "a": "b", "b": 2},
  "d": {"type": "dilate", "input": "k", "radius": 0.05},
  "e": {"type": "erode", "input": "src", "radius": 0.02},
  "ed": {"type": "edge_detect", "input": "e", "width": 0.04, "threshold": 0.2},
  "b2": {"type": "blur", "input": "ed", "radius": 0.1},)";
    if (global)
        nodes += R"(
  "t": {"type": "transform", "input": "b2", "translate": [0.3, 0.1, 0]},
  "h": {"type": "histogram_scan", "input": "d", "position": 0.4},
  "s": {"type": "add", "a": "h", "b": "t"},
  "dt": {"type": "distance_transform", "input": "s", "threshold": 0.8, "signed": true},
  "o": {"type": "add", "a": "dt", "b": "s"}})";
    else
        nodes += R"(
  "mb": {"type": "directional_blur", "input": "b2", "angle": 120, "length": 0.1},
  "s": {"type": "add", "a": "d", "b": "mb"},
  "o": {"type": "blur", "input": "s", "radius": 0.01}})";
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {)" + nodes + R"(, "outputs": {"out": "o"}})";
}

TEST(RasterStages, RegionsAreBitIdenticalToTheWholeBake) {
    for (const bool global : {false, true})
        for (const bool wrap : {true, false}) {
            SCOPED_TRACE(std::string(wrap ? "tileable" : "not tileable") + (global ? ", global nodes" : ""));
            auto p = test::compile_ok(chain_graph(wrap, global));
            ASSERT_TRUE(p);
            const int W = 96, H = 80;
            const Image whole = bake(*p, W, H);
            for (const std::array<int, 4> r :
                 {std::array<int, 4>{0, 0, 40, 30}, {40, 30, 96, 80}, {7, 61, 53, 80}, {90, 0, 96, 5}}) {
                const Image part = bake(*p, W, H, 2, 64, kMaxBlock, r);
                Image crop = Image::uninitialized(r[2] - r[0], r[3] - r[1], 1);
                for (int y = r[1]; y < r[3]; ++y)
                    for (int x = r[0]; x < r[2]; ++x)
                        crop.pixel(x - r[0], y - r[1])[0] = whole.pixel(x, y)[0];
                EXPECT_TRUE(same_bits(part, crop)) << r[0] << "," << r[1] << "," << r[2] << "," << r[3];
            }
        }
}

TEST(RasterStages, BitIdenticalAcrossThreadsTilesAndBlocks) {
    for (const bool global : {false, true}) {
        auto p = test::compile_ok(chain_graph(true, global));
        ASSERT_TRUE(p);
        const Image a = bake(*p, 72, 56, 1, 64, kMaxBlock);
        EXPECT_TRUE(same_bits(a, bake(*p, 72, 56, 2, 7, 16)));
        EXPECT_TRUE(same_bits(a, bake(*p, 72, 56, 3, 13, 48)));
    }
}

TEST(RasterStages, ResolutionCoarsensTheStage) {
    // A coarse stage is sampled bilinearly: close to the full-resolution blur of a smooth input.
    auto fine = test::compile_ok(graph("blur", R"(, "radius": 0.03)"));
    auto coarse = test::compile_ok(graph("blur", R"(, "radius": 0.03, "resolution": 64)"));
    ASSERT_TRUE(fine && coarse);
    const Image a = bake(*fine, 256, 256), b = bake(*coarse, 256, 256);
    EXPECT_FALSE(same_bits(a, b));
    double worst = 0;
    for (size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, static_cast<double>(std::fabs(a.data()[i] - b.data()[i])));
    EXPECT_LT(worst, 0.02);
}

/// Brute force: the maximum (minimum) over the ellipse (dx / (radius W))^2 + (dy / (radius H))^2 <= 1.
Grid morphology_reference(const Grid& in, int W, int H, double radius, bool wrap, bool dilate) {
    Grid out(in.size());
    const double rx = radius * W, ry = radius * H;
    const int nx = static_cast<int>(std::floor(rx + 1e-9)), ny = static_cast<int>(std::floor(ry + 1e-9));
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double best = dilate ? -1e30 : 1e30;
            for (int dy = -ny; dy <= ny; ++dy)
                for (int dx = -nx; dx <= nx; ++dx) {
                    const double qy = ry > 0 ? dy / ry : 0, left = 1 - qy * qy;
                    if (left < 0 || std::abs(dx) > static_cast<int>(std::floor(rx * std::sqrt(left) + 1e-9)))
                        continue;
                    const double v =
                        in[static_cast<size_t>(index(y + dy, H, wrap)) * W + index(x + dx, W, wrap)];
                    best = dilate ? std::max(best, v) : std::min(best, v);
                }
            out[static_cast<size_t>(y) * W + x] = best;
        }
    return out;
}

TEST(RasterMorphology, DilateAndErodeMatchBruteForce) {
    const int W = 40, H = 32;
    for (const bool wrap : {true, false})
        for (const bool dilate : {true, false}) {
            SCOPED_TRACE(std::string(wrap ? "tileable " : "not tileable ") + (dilate ? "dilate" : "erode"));
            auto src = test::compile_ok(source_graph(wrap));
            auto p = test::compile_ok(graph(dilate ? "dilate" : "erode", R"(, "radius": 0.12)", wrap));
            ASSERT_TRUE(src && p);
            const Grid ref = morphology_reference(to_grid(bake(*src, W, H)), W, H, 0.12, wrap, dilate);
            EXPECT_EQ(max_diff(bake(*p, W, H), ref), 0.0);
        }
}

TEST(RasterMorphology, EdgesAreDilationMinusErosionOfTheMask) {
    const int W = 40, H = 32;
    for (const bool wrap : {true, false}) {
        auto src = test::compile_ok(source_graph(wrap));
        auto p = test::compile_ok(graph("edge_detect", R"(, "width": 0.2, "threshold": 0.1)", wrap));
        ASSERT_TRUE(src && p);
        Grid mask = to_grid(bake(*src, W, H));
        for (double& v : mask) v = v > 0.1 ? 1.0 : 0.0;
        const Grid hi = morphology_reference(mask, W, H, 0.1, wrap, true);
        const Grid lo = morphology_reference(mask, W, H, 0.1, wrap, false);
        Grid ref(mask.size());
        for (size_t i = 0; i < ref.size(); ++i) ref[i] = hi[i] - lo[i];
        const Image out = bake(*p, W, H);
        EXPECT_EQ(max_diff(out, ref), 0.0);
        EXPECT_GT(std::count(out.data(), out.data() + out.size(), 1.0f), 0);
    }
}

/// Brute force: the distance (uv units) from each texel to the nearest texel on the other
/// side of the threshold (signed: minus inside), the nearest copy of it when wrapping.
Grid distance_reference(const Grid& in, int W, int H, double threshold, bool wrap, bool signed_) {
    Grid out(in.size());
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const bool inside = in[static_cast<size_t>(y) * W + x] > threshold;
            if (inside && !signed_) {
                out[static_cast<size_t>(y) * W + x] = 0;
                continue;
            }
            double best = 1e30;
            for (int j = 0; j < H; ++j)
                for (int i = 0; i < W; ++i) {
                    if ((in[static_cast<size_t>(j) * W + i] > threshold) == inside) continue;
                    double dx = std::abs(i - x), dy = std::abs(j - y);
                    if (wrap) {
                        dx = std::min(dx, W - dx);
                        dy = std::min(dy, H - dy);
                    }
                    best = std::min(best, std::hypot(dx / W, dy / H));
                }
            out[static_cast<size_t>(y) * W + x] = inside ? -best : best;
        }
    return out;
}

TEST(RasterDistance, MatchesBruteForceEuclideanDistance) {
    const int W = 48, H = 40;
    for (const bool wrap : {true, false})
        for (const bool signed_ : {false, true}) {
            SCOPED_TRACE(std::string(wrap ? "tileable " : "not tileable ") +
                         (signed_ ? "signed" : "unsigned"));
            auto src = test::compile_ok(source_graph(wrap));
            auto p = test::compile_ok(
                graph("distance_transform",
                      std::string(R"(, "threshold": 0.3, "signed": )") + (signed_ ? "true" : "false"), wrap));
            ASSERT_TRUE(src && p);
            const Grid ref = distance_reference(to_grid(bake(*src, W, H)), W, H, 0.3, wrap, signed_);
            EXPECT_LT(max_diff(bake(*p, W, H), ref), 1e-6);
        }
}

TEST(RasterDistance, AnEmptyMaskGivesTheDiagonal) {
    auto p = test::compile_ok(graph("distance_transform", R"(, "threshold": 5)"));
    ASSERT_TRUE(p);
    const Image img = bake(*p, 16, 16);
    for (size_t i = 0; i < img.size(); ++i)
        EXPECT_FLOAT_EQ(img.data()[i], static_cast<float>(std::sqrt(2.0)));
}

TEST(RasterHistogram, AutoLevelsStretchesToTheRange) {
    auto src = test::compile_ok(source_graph());
    auto p = test::compile_ok(graph("auto_levels", ""));
    ASSERT_TRUE(src && p);
    const Image in = bake(*src, 64, 64), out = bake(*p, 64, 64);
    const auto [mn, mx] = std::minmax_element(in.data(), in.data() + in.size());
    for (size_t i = 0; i < in.size(); ++i)
        EXPECT_NEAR(out.data()[i], (in.data()[i] - *mn) / (*mx - *mn), 1e-6);
    EXPECT_EQ(*std::min_element(out.data(), out.data() + out.size()), 0.0f);
    EXPECT_EQ(*std::max_element(out.data(), out.data() + out.size()), 1.0f);
    // Quantiles: about 10% of the texels at or below 0, 10% at or above 1.
    auto q = test::compile_ok(graph("auto_levels", R"(, "low": 0.1, "high": 0.9)"));
    ASSERT_TRUE(q);
    const Image o2 = bake(*q, 64, 64);
    const auto zeros = std::count(o2.data(), o2.data() + o2.size(), 0.0f);
    const auto ones = std::count(o2.data(), o2.data() + o2.size(), 1.0f);
    EXPECT_NEAR(zeros / 4096.0, 0.1, 0.01);
    EXPECT_NEAR(ones / 4096.0, 0.1, 0.01);
}

TEST(RasterHistogram, ScanPositionIsTheFractionAboveHalf) {
    for (const double pos : {0.2, 0.5, 0.8}) {
        auto p = test::compile_ok(
            graph("histogram_scan", R"(, "contrast": 1, "position": )" + std::to_string(pos)));
        ASSERT_TRUE(p);
        const Image out = bake(*p, 64, 64);
        const auto white =
            std::count_if(out.data(), out.data() + out.size(), [](float v) { return v > 0.5f; });
        EXPECT_NEAR(white / 4096.0, pos, 0.01) << pos;
    }
}

TEST(RasterHistogram, RangeMapsMinimumAndMaximum) {
    auto p = test::compile_ok(graph("histogram_range", R"(, "range": 0.4, "position": 0.6)"));
    ASSERT_TRUE(p);
    const Image out = bake(*p, 64, 64);
    EXPECT_FLOAT_EQ(*std::min_element(out.data(), out.data() + out.size()), 0.4f);
    EXPECT_FLOAT_EQ(*std::max_element(out.data(), out.data() + out.size()), 0.8f);
}

TEST(RasterStages, VolumeSlabsAreBitIdenticalAndBlurIs3D) {
    auto p = test::compile_ok(graph("blur", R"(, "radius": 0.08)", false));
    auto src = test::compile_ok(source_graph(false));
    ASSERT_TRUE(p && src);
    const int N = 20;
    VolumeBakeOptions o;
    o.width = o.height = o.depth = N;
    o.threads = 2;
    std::vector<BakedVolume> whole, input;
    bake_3d(*p, o, whole);
    bake_3d(*src, o, input);
    // The reference: three boxes per axis, x, y, then z, of the input extended at the edges.
    const Grid a = box_reference_3d(Grid(input[0].volume.data(), input[0].volume.data() + N * N * N), N, N, N,
                                    0.08, false);
    double worst = 0;
    for (size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, std::fabs(whole[0].volume.data()[i] - a[i]));
    EXPECT_LT(worst, 2e-6);
    raster_test::expect_slabs_match(*p, o, whole, 7);
}

TEST(RasterStages, UnboundContextsSampleTheDefaultStages) {
    // Outside a bake (previews, probes) a stage is the unit square at kDefaultStageSize^2,
    // sampled with wrap: p and p + (1, 0) agree.
    auto p = test::compile_ok(graph("blur", R"(, "radius": 0.02)"));
    ASSERT_TRUE(p);
    EvalContext ctx(*p);
    alignas(64) float x[16], y[16], z[16] = {}, x1[16];
    for (int i = 0; i < 16; ++i) {
        x[i] = 0.05f * i + 0.01f;
        x1[i] = x[i] + 1.0f;
        y[i] = 0.3f;
    }
    Block a = ctx.block(x, y, z, 16), b = ctx.block(x1, y, z, 16);
    const Value va = ctx.input(p->outputs()[0].source, a);
    std::vector<float> first(va.plane(0), va.plane(0) + 16);
    const Value vb = ctx.input(p->outputs()[0].source, b);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(first[static_cast<size_t>(i)], vb.plane(0)[i], 1e-5) << i;
}

TEST(RasterStages, MemoryLimitNamesTheNode) {
    auto p = test::compile_ok(graph("blur", R"(, "radius": 0.02)"));
    ASSERT_TRUE(p);
    BakeOptions o;
    o.width = o.height = 1024;
    const auto needs = plan_bake_stages(*p, o);
    ASSERT_EQ(needs.size(), 1u);
    // Result, input and two scratch buffers of 1024^2 floats.
    EXPECT_EQ(stage_memory(needs), 4u * 1024 * 1024 * sizeof(float));
    EXPECT_FALSE(stage_memory_error(*p, needs, size_t{64} << 20, 0, "g.json"));
    const auto e = stage_memory_error(*p, needs, size_t{8} << 20, 0, "g.json");
    ASSERT_TRUE(e);
    EXPECT_NE(e->find("g.json:3:"), std::string::npos) << *e;
    EXPECT_NE(e->find("node 'r' (blur): its raster stage"), std::string::npos) << *e;
    EXPECT_NE(e->find("over the limit of 8 MiB"), std::string::npos) << *e;
}

TEST(RasterCli, StagesOverTheMemoryLimitAreRefusedNamingTheNodeAndWriteNothing) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(test::temp_dir()) / "raster-cli";
    fs::create_directories(dir);
    const fs::path g = dir / "g.json", out = dir / "out.png";
    fs::remove(out);
    {
        std::FILE* f = std::fopen(g.c_str(), "w");
        ASSERT_TRUE(f);
        const std::string text = graph("blur", R"(, "radius": 0.02)");
        std::fputs(text.c_str(), f);
        std::fclose(f);
    }
    // 2048^2: the images need about 32 MiB, the blur's stage 64 MiB more.
    std::string output;
    const int status =
        test::run_command("'" + test::texgraph_binary() + "' bake '" + g.string() +
                              "' --size 2048 --max-memory 64M --quiet -o '" + out.string() + "'",
                          &output);
    EXPECT_EQ(status, 2) << output;
    EXPECT_NE(output.find(g.string() + ":3:"), std::string::npos) << output;
    EXPECT_NE(output.find("node 'r' (blur): its raster stage (a 2048x2048 buffer"), std::string::npos)
        << output;
    EXPECT_FALSE(fs::exists(out));
    // Within the limit it bakes.
    EXPECT_EQ(test::run_command("'" + test::texgraph_binary() + "' bake '" + g.string() +
                                    "' --size 256 --max-memory 64M --quiet -o '" + out.string() + "'",
                                &output),
              0)
        << output;
    EXPECT_TRUE(fs::exists(out));
}

}  // namespace
}  // namespace texgraph
