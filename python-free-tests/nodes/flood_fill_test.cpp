// flood_fill (lib/nodes/raster_flood.cpp): labels against a breadth-first labelling written
// here (4- and 8-connected, wrapping or not), bounding boxes and gradients against the same
// reference's unwrapped coordinates, pieces joined across the seam, random values per region,
// determinism across threads, tiles and blocks, region and slab bakes bit-identical to the
// one-piece bake, and the connectivity field's error.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "graph/stage.hpp"
#include "nodes/nodes.hpp"
#include "nodes/raster_bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// A graph whose output is flood_fill (node "f", fields `fields`) of mask node "m".
std::string flood_graph(const std::string& mask, const std::string& fields, bool tileable = true) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {"m": )" + mask + R"(, "f": {"type": "flood_fill", "input": "m")" + fields +
           R"(}}, "outputs": {"out": "f"}})";
}

std::string mask_graph(const std::string& mask, bool tileable = true) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {"m": )" + mask + R"(}, "outputs": {"out": "m"}})";
}

// Blobs that cross the tile's edges, and many small cells.
const std::string kBlobs = R"({"type": "perlin", "frequency": 4, "seed": 7})";
const std::string kCells =
    R"({"type": "cellular", "frequency": 9, "output": "f2_minus_f1", "dimensions": "2d", "seed": 2})";

using raster_test::bake;
using raster_test::same_bits;

/// The reference: regions of the mask by breadth-first search from each unvisited texel in
/// raster order, numbered 1, 2, ...; each texel's coordinates unwrapped along the search, and
/// per region its box in those coordinates (the whole axis where it meets itself shifted).
struct Reference {
    int W = 0, H = 0;
    std::vector<int> id;                  // 0 outside the mask
    std::vector<std::array<int, 2>> pos;  // unwrapped coordinates
    std::vector<std::array<int, 2>> lo, hi;
    std::vector<std::array<bool, 2>> spans;
};

Reference bfs_labels(const Image& mask, float threshold, bool corners, bool wrap) {
    Reference r;
    r.W = mask.width();
    r.H = mask.height();
    const int W = r.W, H = r.H;
    r.id.assign(static_cast<size_t>(W) * H, 0);
    r.pos.resize(r.id.size());
    auto in = [&](int x, int y) { return mask.pixel(x, y)[0] > threshold; };
    int next = 0;
    for (int y0 = 0; y0 < H; ++y0)
        for (int x0 = 0; x0 < W; ++x0) {
            if (!in(x0, y0) || r.id[static_cast<size_t>(y0) * W + x0]) continue;
            const int label = ++next;
            std::array<int, 2> lo{x0, y0}, hi{x0, y0};
            std::array<bool, 2> spans{false, false};
            std::deque<std::array<int, 2>> queue{{x0, y0}};
            r.id[static_cast<size_t>(y0) * W + x0] = label;
            r.pos[static_cast<size_t>(y0) * W + x0] = {x0, y0};
            while (!queue.empty()) {
                const auto u = queue.front();
                queue.pop_front();
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        if ((dx == 0 && dy == 0) || (!corners && dx != 0 && dy != 0)) continue;
                        const int ux = u[0] + dx, uy = u[1] + dy;  // unwrapped
                        int x = ((ux % W) + W) % W, y = ((uy % H) + H) % H;
                        if (!wrap && (x != ux || y != uy)) continue;
                        if (!in(x, y)) continue;
                        const size_t k = static_cast<size_t>(y) * W + x;
                        if (r.id[k]) {
                            if (r.pos[k][0] != ux) spans[0] = true;
                            if (r.pos[k][1] != uy) spans[1] = true;
                            continue;
                        }
                        r.id[k] = label;
                        r.pos[k] = {ux, uy};
                        lo = {std::min(lo[0], ux), std::min(lo[1], uy)};
                        hi = {std::max(hi[0], ux), std::max(hi[1], uy)};
                        queue.push_back({ux, uy});
                    }
            }
            if (spans[0]) lo[0] = 0, hi[0] = W - 1;
            if (spans[1]) lo[1] = 0, hi[1] = H - 1;
            r.lo.push_back(lo);
            r.hi.push_back(hi);
            r.spans.push_back(spans);
        }
    return r;
}

TEST(FloodFill, IdsMatchABreadthFirstLabelling) {
    for (const std::string& mask : {kBlobs, kCells})
        for (const bool wrap : {true, false})
            for (const int conn : {4, 8}) {
                const float threshold = mask == kBlobs ? 0.25f : 0.25f;
                SCOPED_TRACE((mask == kBlobs ? std::string("blobs") : std::string("cells")) +
                             (wrap ? ", tileable" : ", not tileable") + ", " + std::to_string(conn));
                const std::string fields = R"(, "output": "id", "threshold": )" + std::to_string(threshold) +
                                           R"(, "connectivity": )" + std::to_string(conn);
                auto p = test::compile_ok(flood_graph(mask, fields, wrap));
                auto m = test::compile_ok(mask_graph(mask, wrap));
                ASSERT_TRUE(p && m);
                const int W = 97, H = 83;
                const Image got = bake(*p, W, H);
                const Reference ref = bfs_labels(bake(*m, W, H), threshold, conn == 8, wrap);
                ASSERT_GT(ref.lo.size(), 3u);
                int wrong = 0;
                for (int y = 0; y < H; ++y)
                    for (int x = 0; x < W; ++x)
                        wrong +=
                            got.pixel(x, y)[0] != static_cast<float>(ref.id[static_cast<size_t>(y) * W + x]);
                EXPECT_EQ(wrong, 0);
            }
}

TEST(FloodFill, BoxesAndGradientsMatchTheReference) {
    for (const bool wrap : {true, false})
        for (const std::string& mask : {kBlobs, kCells}) {
            SCOPED_TRACE(wrap ? "tileable" : "not tileable");
            const float threshold = mask == kBlobs ? 0.25f : 0.25f;
            const std::string t = R"(, "threshold": )" + std::to_string(threshold);
            auto width = test::compile_ok(flood_graph(mask, t + R"(, "output": "bbox_width")", wrap));
            auto height = test::compile_ok(flood_graph(mask, t + R"(, "output": "bbox_height")", wrap));
            auto size = test::compile_ok(flood_graph(mask, t + R"(, "output": "bbox_size")", wrap));
            auto grad =
                test::compile_ok(flood_graph(mask, t + R"(, "output": "gradient", "angle": 30)", wrap));
            auto m = test::compile_ok(mask_graph(mask, wrap));
            ASSERT_TRUE(width && height && size && grad && m);
            const int W = 90, H = 70;
            const Reference ref = bfs_labels(bake(*m, W, H), threshold, false, wrap);
            const Image iw = bake(*width, W, H), ih = bake(*height, W, H), is = bake(*size, W, H),
                        ig = bake(*grad, W, H);
            const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
            double worst = 0;
            int checked = 0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const size_t k = static_cast<size_t>(y) * W + x;
                    if (!ref.id[k]) {
                        ASSERT_EQ(ig.pixel(x, y)[0], 0.0f);
                        ASSERT_EQ(iw.pixel(x, y)[0], 0.0f);
                        continue;
                    }
                    const size_t r = static_cast<size_t>(ref.id[k] - 1);
                    const double w = (ref.hi[r][0] - ref.lo[r][0] + 1) / static_cast<double>(W);
                    const double h = (ref.hi[r][1] - ref.lo[r][1] + 1) / static_cast<double>(H);
                    ASSERT_NEAR(iw.pixel(x, y)[0], w, 1e-6) << x << "," << y;
                    ASSERT_NEAR(ih.pixel(x, y)[0], h, 1e-6) << x << "," << y;
                    ASSERT_NEAR(is.pixel(x, y)[0], std::max(w, h), 1e-6) << x << "," << y;
                    if (ref.spans[r][0] || ref.spans[r][1]) continue;
                    // The ramp across the box: 0.5 at its centre, 0 and 1 at its far corners.
                    const double px = (ref.pos[k][0] + 0.5) / W, py = (ref.pos[k][1] + 0.5) / H;
                    const double cx = (ref.lo[r][0] + ref.hi[r][0] + 1) * 0.5 / W;
                    const double cy = (ref.lo[r][1] + ref.hi[r][1] + 1) * 0.5 / H;
                    const double want = ((px - cx) * c + (py - cy) * s) / (w * c + h * s) + 0.5;
                    worst = std::max(worst, std::fabs(ig.pixel(x, y)[0] - want));
                    ++checked;
                }
            EXPECT_LT(worst, 1e-5);
            EXPECT_GT(checked, W * H / 10);
        }
}

TEST(FloodFill, APieceCutByTheSeamIsOneRegion) {
    // A disc centred on the tile's corner: four quarter discs in the corners of the image, one
    // region when tiling (its box the whole disc).
    const std::string disc =
        R"({"type": "shape", "kind": "disc", "center": [0, 0, 0], "size": 0.2, "softness": 0})";
    for (const bool wrap : {true, false}) {
        auto id = test::compile_ok(flood_graph(disc, R"(, "output": "id")", wrap));
        auto width = test::compile_ok(flood_graph(disc, R"(, "output": "bbox_width")", wrap));
        auto grad = test::compile_ok(flood_graph(disc, R"(, "output": "gradient")", wrap));
        ASSERT_TRUE(id && width && grad);
        const int N = 100;
        const Image a = bake(*id, N, N), w = bake(*width, N, N), g = bake(*grad, N, N);
        std::set<float> ids(a.data(), a.data() + a.size());
        ids.erase(0.0f);
        // Not tiling, the shape has no copies: the one quarter disc in the top left corner.
        EXPECT_EQ(ids.size(), 1u);
        EXPECT_NEAR(w.pixel(0, 0)[0], wrap ? 0.4 : 0.2, 0.021);
        // Left to right across the disc: from near 0 at its left edge (the image's right side)
        // to near 1 at its right edge (the image's left side), when tiling.
        if (wrap) {
            EXPECT_LT(g.pixel(N - 19, 0)[0], 0.06f);
            EXPECT_GT(g.pixel(18, 0)[0], 0.94f);
            EXPECT_NEAR(g.pixel(0, 0)[0], 0.5f, 0.03f);
        }
    }
}

TEST(FloodFill, ABandAroundTheTileSpansTheAxis) {
    // A horizontal band all around the tile meets itself: its box is the whole width.
    const std::string band = R"({"type": "gradient", "direction": [0, 1, 0], "center": [0, 0.5, 0]})";
    auto width = test::compile_ok(flood_graph(band, R"(, "output": "bbox_width", "threshold": 0.6)"));
    auto height = test::compile_ok(flood_graph(band, R"(, "output": "bbox_height", "threshold": 0.6)"));
    ASSERT_TRUE(width && height);
    const Image w = bake(*width, 64, 64), h = bake(*height, 64, 64);
    EXPECT_FLOAT_EQ(w.pixel(10, 60)[0], 1.0f);
    EXPECT_NEAR(h.pixel(10, 60)[0], 0.4, 1.0 / 64 + 1e-6);
}

TEST(FloodFill, RandomValuesAreOnePerRegionAndFollowTheSeed) {
    const std::string t = R"(, "threshold": 0.25)";
    auto id = test::compile_ok(flood_graph(kCells, t + R"(, "output": "id")"));
    auto r1 = test::compile_ok(flood_graph(kCells, t + R"(, "seed": 1)"));
    auto r2 = test::compile_ok(flood_graph(kCells, t + R"(, "seed": 2)"));
    auto colour = test::compile_ok(flood_graph(kCells, t + R"(, "output": "random_color", "seed": 1)"));
    ASSERT_TRUE(id && r1 && r2 && colour);
    const int N = 128;
    const Image ids = bake(*id, N, N), a = bake(*r1, N, N), b = bake(*r2, N, N), c = bake(*colour, N, N);
    ASSERT_EQ(c.channels(), 3);
    std::map<float, float> value_of;
    std::set<float> values;
    int differ = 0, inside = 0;
    for (int y = 0; y < N; ++y)
        for (int x = 0; x < N; ++x) {
            const float i = ids.pixel(x, y)[0], v = a.pixel(x, y)[0];
            if (i == 0.0f) {
                EXPECT_EQ(v, 0.0f);
                continue;
            }
            EXPECT_GE(v, 0.0f);
            EXPECT_LT(v, 1.0f);
            const auto [it, fresh] = value_of.emplace(i, v);
            EXPECT_EQ(it->second, v) << "region " << i << " has two values";
            if (fresh) values.insert(v);
            differ += v != b.pixel(x, y)[0];
            ++inside;
            // The colour's first channel is the random value of the same seed.
            EXPECT_EQ(c.pixel(x, y)[0], v);
        }
    EXPECT_GT(value_of.size(), 40u);
    EXPECT_EQ(values.size(), value_of.size());  // distinct per region
    EXPECT_GT(differ, inside * 9 / 10);
    double mean = 0;
    for (float v : values) mean += v;
    EXPECT_NEAR(mean / values.size(), 0.5, 0.1);
}

TEST(FloodFill, BitIdenticalAcrossThreadsTilesBlocksAndRegions) {
    for (const std::string output : {"random", "gradient"}) {
        auto p =
            test::compile_ok(flood_graph(kCells, R"(, "threshold": 0.25, "connectivity": 8, "output": ")" +
                                                     output + R"(", "angle_variation": 0.5)"));
        ASSERT_TRUE(p);
        const int W = 120, H = 88;
        const Image a = bake(*p, W, H, 1, 64, kMaxBlock);
        EXPECT_TRUE(same_bits(a, bake(*p, W, H, 2, 7, 16)));
        EXPECT_TRUE(same_bits(a, bake(*p, W, H, 3, 13, 48)));
        for (const std::array<int, 4> r :
             {std::array<int, 4>{0, 0, 50, 40}, {61, 30, 120, 88}, {100, 80, 120, 88}}) {
            const Image part = bake(*p, W, H, 2, 64, kMaxBlock, r);
            Image crop = Image::uninitialized(r[2] - r[0], r[3] - r[1], 1);
            for (int y = r[1]; y < r[3]; ++y)
                for (int x = r[0]; x < r[2]; ++x) crop.pixel(x - r[0], y - r[1])[0] = a.pixel(x, y)[0];
            EXPECT_TRUE(same_bits(part, crop)) << output << " " << r[0] << "," << r[1];
        }
    }
}

TEST(FloodFill, VolumeSlabsAreBitIdenticalAndRegionsAre3D) {
    // Balls of a 3D Worley pattern: connected through z as well.
    const std::string cells = R"({"type": "cellular", "frequency": 3, "output": "f2_minus_f1", "seed": 4})";
    auto p = test::compile_ok(flood_graph(cells, R"(, "threshold": 0.08, "output": "id")"));
    ASSERT_TRUE(p);
    const int N = 24;
    VolumeBakeOptions o;
    o.width = o.height = o.depth = N;
    o.threads = 2;
    std::vector<BakedVolume> whole;
    bake_3d(*p, o, whole);
    const float* v = whole[0].volume.data();
    // Slices share regions: a region's id appears in more than one slice.
    std::map<float, std::set<int>> slices;
    for (int k = 0; k < N; ++k)
        for (int i = 0; i < N * N; ++i)
            if (v[static_cast<size_t>(k) * N * N + i] > 0)
                slices[v[static_cast<size_t>(k) * N * N + i]].insert(k);
    size_t deep = 0;
    for (const auto& s : slices) deep += s.second.size() > 1;
    EXPECT_GT(deep, slices.size() / 2);
    raster_test::expect_slabs_match(*p, o, whole, 10);
}

TEST(FloodFill, ItsLabelsCountInTheMemoryEstimate) {
    // Result and input (a float each), the parents overwritten by the pieces (4 bytes a
    // texel), and per chunk root 16 bytes (its index, number, root and rank) or, for the box
    // outputs, 80 bytes; at most a root per two texels.
    const size_t texels = 256 * 256;
    for (const bool boxes : {false, true}) {
        auto p = test::compile_ok(flood_graph(kCells, boxes ? R"(, "output": "gradient")" : ""));
        ASSERT_TRUE(p);
        BakeOptions o;
        o.width = o.height = 256;
        o.region = {0, 0, 16, 16};  // a global node: the whole domain all the same
        const auto needs = plan_bake_stages(*p, o);
        ASSERT_EQ(needs.size(), 1u);
        // The result covers the region and a texel around it (for the interpolation).
        EXPECT_EQ(stage_memory(needs),
                  18 * 18 * 4 + texels * 4 + texels * 4 + texels / 2 * (boxes ? 80 : 16));
    }
}

TEST(FloodFill, ConnectivityMustBeFourOrEight) {
    const std::string text = flood_graph(kBlobs, R"(, "connectivity": 6)");
    const Diagnostics d = test::compile_diags(text);
    EXPECT_TRUE(d.has_errors());
    const std::string s = d.format();
    EXPECT_NE(s.find("node 'f' (flood_fill): field 'connectivity' must be 4 or 8, got 6"), std::string::npos)
        << s;
    EXPECT_NE(s.find("test.json:" + test::at(text, "6}")), std::string::npos) << s;
}

}  // namespace
}  // namespace texgraph
