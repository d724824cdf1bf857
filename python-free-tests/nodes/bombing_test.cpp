// The bomb node against analytic areas, its own outputs and the relations between its
// blend modes.
//
// Sizes are in cells: a bomb of scale s is s cells wide, so with one bomb per cell and no
// overlap the covered fraction is the shape's area in cells^2 (pi s^2 / 4 for a disc),
// whatever `cells` is.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <set>

#include "bake/bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

std::string bomb_graph(const std::string& fields, bool tileable = true, const std::string& extra_nodes = "") {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {)" + extra_nodes + R"("b": {"type": "bomb")" + fields +
           R"(}}, "outputs": {"out": "b"}})";
}

Image bake(const std::string& graph, int size = 512) {
    auto p = test::compile_ok(graph);
    if (!p) return Image();
    BakeOptions o;
    o.width = o.height = size;
    o.threads = 2;
    auto images = bake_2d(*p, o);
    return std::move(images.at(0).image);
}

double mean(const Image& img) {
    double sum = 0.0;
    for (size_t i = 0; i < img.size(); ++i) sum += img.data()[i];
    return img.size() ? sum / static_cast<double>(img.size()) : 0.0;
}

/// Output 0 of a program at explicit 2D points (a planar block at z = 0, as a 2D bake makes).
std::vector<float> eval_planar(const Program& p, const std::vector<float>& x, const std::vector<float>& y) {
    return test::eval_points(p, x, y, std::vector<float>(x.size(), 0.0f), /*planar=*/true);
}

// A hard-edged bomb at the centre of every cell, not rotated: nothing overlaps, so the
// mask's mean is the shape's area in cells^2.
TEST(Bomb, CoverageOfCentredShapesIsTheirArea) {
    const std::string fixed =
        R"(, "cells": 4, "jitter": 0, "rotation_max": 0, "scale_min": 0.75, "scale_max": 0.75, "softness": 0,
           "output": "mask")";
    const double s = 0.75;
    // Squares 96 pixels wide fall on pixel edges; the curved edges' quantisation stays well
    // below 0.2% at 512^2 with 16 bombs.
    EXPECT_NEAR(mean(bake(bomb_graph(fixed + R"(, "shape": "disc")"))), M_PI * s * s / 4, 2e-3);
    EXPECT_NEAR(mean(bake(bomb_graph(fixed + R"(, "shape": "square")"))), s * s, 2e-3);
    EXPECT_NEAR(mean(bake(bomb_graph(fixed + R"(, "shape": "ellipse", "aspect": 0.5)"))), M_PI * s * s / 8,
                2e-3);
}

TEST(Bomb, CoverageGrowsWithDensityAndIsZeroWithoutBombs) {
    const std::string fixed =
        R"(, "cells": 8, "instances": 4, "scale_min": 0.3, "scale_max": 0.6, "output": "mask")";
    double previous = -1.0;
    for (double d : {0.0, 0.1, 0.3, 0.6, 1.0}) {
        const double m = mean(bake(bomb_graph(fixed + ", \"density\": " + std::to_string(d)), 256));
        SCOPED_TRACE(d);
        if (d == 0.0) {
            EXPECT_EQ(m, 0.0);
        } else {
            EXPECT_GT(m, previous + 0.02);
        }
        previous = m;
    }
}

// One bomb in the whole tile (cells = 1), a square of side 0.8 turned by 30 degrees: it
// reaches 0.8 / 2 * (cos 30 + sin 30) = 0.546 from its centre along each axis, so it always
// crosses its cell's borders (and the tile's: it wraps), and its copies one tile apart do
// not overlap it. Its coverage is its area wherever the jitter puts it.
TEST(Bomb, RotatedSquareCrossingCellBordersKeepsItsArea) {
    for (int seed : {1, 2, 3, 4, 5}) {
        SCOPED_TRACE(seed);
        const Image img =
            bake(bomb_graph(R"(, "cells": 1, "shape": "square", "rotation_min": 30, "rotation_max": 30,
            "scale_min": 0.8, "scale_max": 0.8, "softness": 0, "output": "mask", "seed": )" +
                            std::to_string(seed)));
        EXPECT_NEAR(mean(img), 0.64, 2e-3);
    }
}

// With `add`, the mask counts the bombs over each point; its mean over the tile is the sum of
// the bombs' areas divided by the tile's, exactly (every bomb lies in the tile once, up to
// wrapping). Bombs 3.9 cells wide at any angle need the widest neighbour search (3 cells
// each way): a bomb cut at a cell border would lower the sum.
TEST(Bomb, LargeRotatedBombsAreNeverCut) {
    for (const char* shape : {"square", "disc"}) {
        SCOPED_TRACE(shape);
        const double s = 3.9;
        const double area = std::string(shape) == "square" ? s * s : M_PI * s * s / 4;
        const Image img = bake(bomb_graph(std::string(R"(, "cells": 3, "instances": 2, "blend": "add",
            "scale_min": 3.9, "scale_max": 3.9, "softness": 0, "output": "mask", "shape": ")") +
                                          shape + "\""));
        EXPECT_NEAR(mean(img), 2 * area, 2 * area * 3e-3);
    }
}

TEST(Bomb, RandomValueIsConstantOverEachBombAndIdsAreDistinct) {
    // Centred, separate discs: 64 bombs, each its own region.
    const std::string fixed =
        R"(, "cells": 8, "jitter": 0, "scale_min": 0.7, "scale_max": 0.7, "softness": 0.2)";
    const Image ids = bake(bomb_graph(fixed + R"(, "output": "id")"), 256);
    const Image rnd = bake(bomb_graph(fixed + R"(, "output": "random")"), 256);
    const Image mask = bake(bomb_graph(fixed + R"(, "output": "mask")"), 256);
    std::map<float, float> value_of;
    std::set<float> values;
    for (size_t i = 0; i < ids.size(); ++i) {
        const float id = ids.data()[i];
        ASSERT_EQ(id == 0.0f, mask.data()[i] == 0.0f) << i;  // an id exactly where there is a bomb
        if (id == 0.0f) {
            EXPECT_EQ(rnd.data()[i], 0.0f);
            continue;
        }
        EXPECT_EQ(id, std::floor(id));
        const auto [it, fresh] = value_of.emplace(id, rnd.data()[i]);
        if (fresh) values.insert(rnd.data()[i]);
        ASSERT_EQ(it->second, rnd.data()[i]) << "bomb " << id << " changes its random value";
    }
    EXPECT_EQ(value_of.size(), 64u);  // one id per bomb
    EXPECT_EQ(values.size(), 64u);    // and a random value of its own (24 bits: no collision here)
    for (float v : values) {
        EXPECT_GE(v, 0.0f);
        EXPECT_LT(v, 1.0f);
    }
}

TEST(Bomb, BlendAddIsAtLeastMaxWhichIsAtLeastTopmost) {
    const std::string fixed =
        R"(, "cells": 5, "instances": 4, "scale_min": 0.5, "scale_max": 1.5, "value_variation": 0.8, "seed": 9)";
    for (const char* softness : {"0", "0.5"}) {
        SCOPED_TRACE(softness);
        const std::string f = fixed + ", \"softness\": " + softness;
        const Image add = bake(bomb_graph(f + R"(, "blend": "add")"), 128);
        const Image max = bake(bomb_graph(f + R"(, "blend": "max")"), 128);
        const Image top = bake(bomb_graph(f + R"(, "blend": "topmost")"), 128);
        const Image add_m = bake(bomb_graph(f + R"(, "blend": "add", "output": "mask")"), 128);
        const Image max_m = bake(bomb_graph(f + R"(, "blend": "max", "output": "mask")"), 128);
        const Image top_m = bake(bomb_graph(f + R"(, "blend": "topmost", "output": "mask")"), 128);
        size_t overlaps = 0;
        for (size_t i = 0; i < add.size(); ++i) {
            ASSERT_GE(add.data()[i], max.data()[i]) << i;
            ASSERT_GE(add_m.data()[i], max_m.data()[i]) << i;
            // Painting over keeps at least the most opaque layer: 1 - prod(1 - a) >= max a.
            ASSERT_GE(top_m.data()[i], max_m.data()[i] - 1e-6f) << i;
            ASSERT_LE(top_m.data()[i], 1.0f + 1e-6f) << i;
            if (softness[0] == '0' && softness[1] == '\0') {
                // Hard edges: the front bomb alone shows, no brighter than the brightest.
                ASSERT_GE(max.data()[i], top.data()[i]) << i;
                ASSERT_EQ(top_m.data()[i], max_m.data()[i]) << i;
            }
            overlaps += add_m.data()[i] > 1.5f;
        }
        EXPECT_GT(overlaps, add.size() / 10);  // the relations were tested where bombs overlap
        EXPECT_GT(mean(add), mean(max) + 0.05);
    }
}

// priority "value": the bomb with the higher random value lies on top. With value_variation
// 1 a bomb's value is its random value, so with hard edges the front bomb is the brightest:
// topmost equals max, and equals the random output.
TEST(Bomb, PriorityByValuePutsTheBrightestBombOnTop) {
    const std::string common =
        R"(, "cells": 5, "instances": 4, "scale_min": 0.6, "scale_max": 1.4, "value_variation": 1, "softness": 0,
           "seed": 4)";
    const std::string fixed = common + R"(, "priority": "value")";
    const Image top = bake(bomb_graph(fixed), 128);
    const Image max = bake(bomb_graph(fixed + R"(, "blend": "max")"), 128);
    const Image rnd = bake(bomb_graph(fixed + R"(, "output": "random")"), 128);
    const Image random_order = bake(bomb_graph(common), 128);
    size_t differs = 0;
    for (size_t i = 0; i < top.size(); ++i) {
        ASSERT_EQ(top.data()[i], max.data()[i]) << i;
        ASSERT_EQ(top.data()[i], rnd.data()[i]) << i;
        differs += random_order.data()[i] != top.data()[i];
    }
    EXPECT_GT(differs, top.size() / 50);  // a random order puts other bombs in front
}

// The stamp sees the bomb's local coordinates: (0.5, 0.5) at its centre, one local unit per
// `scale` cells, turned with the bomb.
TEST(Bomb, StampIsEvaluatedInLocalCoordinates) {
    for (int rotation : {0, 90, 30}) {
        SCOPED_TRACE(rotation);
        const std::string r = std::to_string(rotation);
        auto p = test::compile_ok(bomb_graph(R"(, "cells": 4, "jitter": 0, "scale_min": 0.8, "scale_max": 0.8,
            "softness": 0, "shape": "square", "stamp": "px", "rotation_min": )" +
                                                 r + ", \"rotation_max\": " + r,
                                             true, R"("px": {"type": "position", "axis": "x"}, )"));
        ASSERT_TRUE(p);
        // Points around the centre of cell (1, 2), at (0.375, 0.625).
        std::vector<float> x, y;
        std::vector<std::pair<float, float>> offsets;  // in cells
        for (int i = 0; i < 16; ++i) {
            const float ox = 0.05f * static_cast<float>(i % 4) - 0.07f,
                        oy = 0.04f * static_cast<float>(i / 4) - 0.06f;
            offsets.push_back({ox, oy});
            x.push_back(0.375f + ox / 4);
            y.push_back(0.625f + oy / 4);
        }
        const auto v = eval_planar(*p, x, y);
        const double th = rotation * M_PI / 180;
        for (size_t i = 0; i < v.size(); ++i) {
            const auto [ox, oy] = offsets[i];
            // Local x = (R(-theta) offset).x / scale + 0.5.
            const double expect = (std::cos(th) * ox + std::sin(th) * oy) / 0.8 + 0.5;
            EXPECT_NEAR(v[i], expect, 1e-5) << i;
        }
    }
}

TEST(Bomb, StampShapeUsesTheStampAsCoverage) {
    const std::string fixed =
        R"(, "cells": 4, "jitter": 0, "rotation_max": 0, "scale_min": 0.5, "scale_max": 0.5,
        "softness": 0, "shape": "input", "output": "mask")";
    EXPECT_NEAR(mean(bake(bomb_graph(fixed + R"(, "stamp": 0.5)"), 256)), 0.5 * 0.25, 1e-4);
    EXPECT_NEAR(mean(bake(bomb_graph(fixed + R"(, "stamp": 2)"), 256)), 0.25, 1e-4);  // clamped to 1
}

// Bombs that cross the tile's edge reappear on the other side: the same bomb (same id) on
// both sides of u = 0, and every value equal one tile away.
TEST(Bomb, BombsCrossingTheTileEdgeWrap) {
    const std::string fields =
        R"(, "cells": 3, "instances": 3, "scale_min": 1, "scale_max": 1.6, "output": "id")";
    auto p = test::compile_ok(bomb_graph(fields));
    ASSERT_TRUE(p);
    std::vector<float> xl, xr, y, xl1, y1;
    for (int i = 0; i < 256; ++i) {
        const float yy = (static_cast<float>(i) + 0.5f) / 256;
        xl.push_back(-0.002f);
        xr.push_back(0.002f);
        xl1.push_back(0.998f);
        y.push_back(yy);
    }
    const auto left = eval_planar(*p, xl, y), right = eval_planar(*p, xr, y),
               far_left = eval_planar(*p, xl1, y);
    size_t same_bomb = 0;
    for (size_t i = 0; i < left.size(); ++i) {
        same_bomb += left[i] != 0.0f && left[i] == right[i];
        EXPECT_EQ(left[i], far_left[i]) << i;  // -0.002 and 0.998 are one tile apart
    }
    EXPECT_GT(same_bomb, left.size() / 2);
}

// The stamp's path too: a noise stamp at per-bomb offsets, tinted, in bombs that cross the
// edge, matches one tile away.
TEST(Bomb, StampedBombsMatchAcrossTheWrap) {
    auto p = test::compile_ok(bomb_graph(R"(, "cells": 3, "instances": 3, "scale_min": 1, "scale_max": 1.6,
        "stamp": "n", "stamp_offset": true, "color_variation": 0.5, "softness": 0.3)",
                                         true, R"("n": {"type": "perlin", "frequency": 3}, )"));
    ASSERT_TRUE(p);
    constexpr size_t n = 256;
    std::vector<float> x0(n), y0(n), x1(n), y1(n), z(n, 0.0f);
    for (size_t i = 0; i < n; ++i) {
        x0[i] = 0.01f * static_cast<float>(i % 8) - 0.04f;  // around the left edge
        y0[i] = (static_cast<float>(i) + 0.5f) / n;
        x1[i] = x0[i] + 1.0f;
        y1[i] = y0[i] - 1.0f;
    }
    EvalContext ctx(*p);
    Block a = ctx.block(x0.data(), y0.data(), z.data(), n), b = ctx.block(x1.data(), y1.data(), z.data(), n);
    a.z_const = b.z_const = true;
    const Value va = ctx.input(p->outputs()[0].source, a), vb = ctx.input(p->outputs()[0].source, b);
    ASSERT_EQ(va.channels(), 3);
    double covered = 0;
    for (int c = 0; c < 3; ++c)
        for (size_t i = 0; i < n; ++i) {
            EXPECT_NEAR(va.plane(c)[i], vb.plane(c)[i], 1e-4) << c << " " << i;
            covered += va.plane(c)[i] != 0.0f;
        }
    EXPECT_GT(covered, n);
}

// The result is a function of the point alone: scattered points in one block (too spread
// for the block's bomb table) give the same bits as each point in a block of its own, and
// bakes the same bits whatever the tiles and blocks.
TEST(Bomb, ValuesDependOnThePointAlone) {
    const std::string graph = bomb_graph(R"(, "cells": 64, "instances": 4, "scale_min": 0.5, "scale_max": 2,
        "stamp": "n", "stamp_offset": true, "softness": 0.5, "value_variation": 0.5)",
                                         true, R"("n": {"type": "perlin", "frequency": 2}, )");
    auto p = test::compile_ok(graph);
    ASSERT_TRUE(p);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> x(kMaxBlock), y(kMaxBlock);
    for (size_t i = 0; i < kMaxBlock; ++i) {
        x[i] = u(rng);
        y[i] = u(rng);
    }
    const auto together = eval_planar(*p, x, y);
    for (size_t i = 0; i < kMaxBlock; i += 37) {
        const std::vector<float> xi(16, x[i]), yi(16, y[i]);
        ASSERT_EQ(eval_planar(*p, xi, yi)[0], together[i]) << i;
    }
    BakeOptions o;
    o.width = o.height = 96;
    o.threads = 1;
    const Image reference = std::move(bake_2d(*p, o).at(0).image);
    o.threads = 2;
    o.tile_size = 13;
    o.block_size = 48;
    const Image other = std::move(bake_2d(*p, o).at(0).image);
    ASSERT_EQ(reference.size(), other.size());
    EXPECT_EQ(std::memcmp(reference.data(), other.data(), reference.size() * sizeof(float)), 0);
    size_t nonzero = 0;
    for (size_t i = 0; i < reference.size(); ++i) nonzero += reference.data()[i] != 0.0f;
    EXPECT_GT(nonzero, reference.size() / 2);
}

// Topmost without a stamp to evaluate goes through the per-run stack kernel
// (noise::bomb_topmost); with a stamp through per-point fragment lists. A stamp node that is
// exactly the constant (clamp(perlin, v, v)) must give the same bits as the constant, over
// many overlapping soft bombs (more than kBombMaxFragments per point), hard ones (the cut
// after the first opaque fragment), equal keys (one cell per tile: the same bomb through
// several wrapped slots), every output, colours, and in bakes (the dense table, across
// tiles and blocks) as at scattered points (bombs made as they come) and in volumes.
TEST(Bomb, TopmostWithoutStampGivesTheStampedPathsBits) {
    struct Case {
        const char* fields;
        bool colour;  // the stamp is [0.3, -0.5, 2] rather than 1
        bool volume;  // also in a volume (not for the widest bombs: 7^3 cells of slots)
    };
    const Case cases[] = {
        {R"(, "cells": 3, "instances": 16, "scale_min": 2, "scale_max": 4, "softness": 0.7)", false, false},
        {R"(, "cells": 3, "instances": 16, "scale_min": 2, "scale_max": 4, "softness": 0)", false, false},
        {R"(, "cells": 1, "instances": 7, "scale_max": 2, "softness": 0.5)", false, true},
        {R"(, "cells": 2, "instances": 9, "scale_max": 3, "softness": 0.4, "shape": "ellipse", "aspect": 0.3)",
         false, true},
        {R"(, "cells": 5, "instances": 6, "scale_max": 2, "softness": 0.2, "color_variation": 0.6,
            "value_variation": 0.5, "priority": "value")",
         false, false},
        {R"(, "cells": 4, "instances": 8, "scale_max": 2, "softness": 0.3)", true, true},
        {R"(, "cells": 4, "instances": 8, "scale_max": 2, "softness": 0.3, "color_variation": 0.4)", true,
         false},
    };
    const std::string one =
        R"("p": {"type": "perlin", "frequency": 3}, "s": {"type": "clamp", "input": "p", "min": 1, "max": 1}, )";
    const std::string rgb =
        R"("p": {"type": "perlin", "frequency": 3},
           "r": {"type": "clamp", "input": "p", "min": 0.3, "max": 0.3},
           "g": {"type": "clamp", "input": "p", "min": -0.5, "max": -0.5},
           "bl": {"type": "clamp", "input": "p", "min": 2, "max": 2},
           "s": {"type": "combine", "r": "r", "g": "g", "b": "bl"}, )";
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f), wide(-40.0f, 40.0f);
    test::Points near, far;
    for (size_t i = 0; i < 256; ++i) {
        near.add(u(rng), u(rng), u(rng));
        if (i % 2) far.add(wide(rng), wide(rng), wide(rng));
    }
    size_t painted = 0;
    for (const Case& c : cases)
        for (const char* output : {"value", "mask", "random", "id"})
            for (const char* shape : {"", "input"})
                for (const char* domain : {"plane", "volume"}) {
                    // Only `input` shapes read the stamp for the mask, random and id outputs.
                    if (std::string(output) != "value" && !*shape) continue;
                    if (*shape && std::strstr(c.fields, "\"shape\"")) continue;
                    if (std::string(domain) == "volume" && !c.volume) continue;
                    std::string fields = std::string(c.fields) + R"(, "output": ")" + output +
                                         R"(", "domain": ")" + domain + "\"";
                    if (*shape) fields += R"(, "shape": ")" + std::string(shape) + "\"";
                    const std::string constant = c.colour ? "[0.3, -0.5, 2]" : "1";
                    SCOPED_TRACE(fields);
                    auto fast = test::compile_ok(bomb_graph(fields + R"(, "stamp": )" + constant));
                    auto lists = test::compile_ok(
                        bomb_graph(fields + R"(, "stamp": "s")", true, c.colour ? rgb : one));
                    ASSERT_TRUE(fast && lists);
                    for (const test::Points* pts : {&near, &far})
                        for (bool planar : {true, false}) {
                            if (!planar && std::string(domain) == "plane") continue;
                            const auto a = test::eval_channels(*fast, *pts, planar);
                            const auto b = test::eval_channels(*lists, *pts, planar);
                            ASSERT_EQ(a.size(), b.size());
                            for (size_t ch = 0; ch < a.size(); ++ch) {
                                ASSERT_EQ(a[ch].size(), b[ch].size());
                                ASSERT_EQ(
                                    std::memcmp(a[ch].data(), b[ch].data(), a[ch].size() * sizeof(float)), 0)
                                    << ch << " planar " << planar;
                                for (float v : a[ch]) painted += v != 0.0f;
                            }
                        }
                    if (std::string(domain) == "plane") {
                        BakeOptions o;
                        o.width = o.height = 64;
                        o.threads = 2;
                        const Image a = std::move(bake_2d(*fast, o).at(0).image);
                        o.tile_size = 13;
                        o.block_size = 48;
                        const Image b = std::move(bake_2d(*lists, o).at(0).image);
                        ASSERT_EQ(a.size(), b.size());
                        ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
                    }
                }
    EXPECT_GT(painted, 10000u);
}

// Bomb nodes share their per-thread scratch and keep their bomb tables across blocks: nodes
// that see the same cells (a and c) but not the same bombs, and one (b) evaluated as another's
// stamp while that one is live, give the bits each gives alone.
TEST(Bomb, NodesSharingTheScratchKeepTheirOwnBombs) {
    const std::string a = R"("type": "bomb", "cells": 6, "instances": 3, "seed": 1, "softness": 0.3)";
    const std::string b = R"("type": "bomb", "cells": 9, "instances": 2, "seed": 2, "shape": "square")";
    const std::string c =
        R"("type": "bomb", "cells": 6, "instances": 3, "seed": 3, "softness": 0.3, "stamp": "b")";
    auto both =
        test::compile_ok(R"({"texgraph": 1, "nodes": {"a": {)" + a + R"(}, "b": {)" + b + R"(}, "c": {)" + c +
                         R"(}, "s": {"type": "add", "a": "a", "b": "c"}}, "outputs": {"out": "s"}})");
    auto only_a =
        test::compile_ok(R"({"texgraph": 1, "nodes": {"a": {)" + a + R"(}}, "outputs": {"out": "a"}})");
    auto only_c = test::compile_ok(R"({"texgraph": 1, "nodes": {"b": {)" + b + R"(}, "c": {)" + c +
                                   R"(}}, "outputs": {"out": "c"}})");
    ASSERT_TRUE(both && only_a && only_c);
    BakeOptions o;
    o.width = o.height = 96;
    o.threads = 2;
    const Image s = std::move(bake_2d(*both, o).at(0).image);
    const Image ia = std::move(bake_2d(*only_a, o).at(0).image);
    const Image ic = std::move(bake_2d(*only_c, o).at(0).image);
    ASSERT_EQ(s.size(), ia.size());
    size_t both_painted = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        ASSERT_EQ(s.data()[i], ia.data()[i] + ic.data()[i]) << i;
        both_painted += ia.data()[i] > 0.0f && ic.data()[i] > 0.0f;
    }
    EXPECT_GT(both_painted, s.size() / 10);
}

// In a volume, discs are spheres: centred, separate spheres 0.8 cells wide fill
// pi / 6 * 0.8^3 of it. The 3D bake evaluates slices (planar blocks at each z), as
// `texgraph bake --depth` does.
TEST(Bomb, VolumeBombsAreSpheres) {
    auto p = test::compile_ok(bomb_graph(R"(, "domain": "volume", "cells": 2, "jitter": 0, "scale_min": 0.8,
        "scale_max": 0.8, "softness": 0, "output": "mask")"));
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = o.height = o.depth = 128;  // spheres 51.2 voxels wide
    o.threads = 2;
    std::vector<BakedVolume> v;
    bake_3d(*p, o, v);
    const Volume& vol = v.at(0).volume;
    double sum = 0.0;
    for (size_t i = 0; i < vol.size(); ++i) sum += vol.data()[i];
    EXPECT_NEAR(sum / static_cast<double>(vol.size()), M_PI / 6 * 0.8 * 0.8 * 0.8, 2e-3);
    // Slices differ (z matters), unlike the plane domain.
    EXPECT_EQ(*vol.voxel(32, 32, 32), 1.0f);  // a centre
    EXPECT_EQ(*vol.voxel(32, 32, 4), 0.0f);   // above it, in the same cell
}

// Spheres 1.8 cells wide, anywhere in their cells (jitter 1): with `add` the mask's mean is
// the sum of their volumes, 2 * pi / 6 * 1.8^3 per cell, unless the neighbour search (2 cells
// in x and y, 1 in z) cuts some.
TEST(Bomb, LargeVolumeBombsAreNeverCut) {
    auto p =
        test::compile_ok(bomb_graph(R"(, "domain": "volume", "cells": 2, "instances": 2, "scale_min": 1.8,
        "scale_max": 1.8, "softness": 0, "blend": "add", "output": "mask", "seed": 3)"));
    ASSERT_TRUE(p);
    VolumeBakeOptions o;
    o.width = o.height = o.depth = 64;
    o.threads = 2;
    std::vector<BakedVolume> v;
    bake_3d(*p, o, v);
    const Volume& vol = v.at(0).volume;
    double sum = 0.0;
    for (size_t i = 0; i < vol.size(); ++i) sum += vol.data()[i];
    const double expect = 2 * M_PI / 6 * 1.8 * 1.8 * 1.8;
    EXPECT_NEAR(sum / static_cast<double>(vol.size()), expect, expect * 5e-3);
}

TEST(Bomb, OutputIsAColourForColourStampsAndColourVariation) {
    auto grey = test::compile_ok(bomb_graph(""));
    auto tinted = test::compile_ok(bomb_graph(R"(, "color_variation": 0.5)"));
    auto stamped = test::compile_ok(bomb_graph(R"(, "stamp": [1, 0.5, 0.25])"));
    auto mask = test::compile_ok(bomb_graph(R"(, "stamp": [1, 0.5, 0.25], "output": "mask")"));
    ASSERT_TRUE(grey && tinted && stamped && mask);
    EXPECT_EQ(grey->outputs()[0].type, ValueType::Float);
    EXPECT_EQ(tinted->outputs()[0].type, ValueType::Color);
    EXPECT_EQ(stamped->outputs()[0].type, ValueType::Color);
    EXPECT_EQ(mask->outputs()[0].type, ValueType::Float);
}

TEST(Bomb, ReportsRangesThatAreBackwards) {
    const auto d = test::compile_diags(bomb_graph(R"(, "scale_min": 2, "scale_max": 1, "rotation_min": 10,
        "rotation_max": -10)"));
    ASSERT_EQ(d.error_count(), 2u) << d.format();
    EXPECT_EQ(d.items()[0].field, "scale_max");
    EXPECT_EQ(d.items()[1].field, "rotation_max");
}

TEST(Bomb, RoundsCellsInTileableGraphsWithAWarning) {
    const auto d = test::compile_diags(bomb_graph(R"(, "cells": 4.4)"));
    ASSERT_EQ(d.items().size(), 1u) << d.format();
    EXPECT_EQ(d.items()[0].severity, Severity::Warning);
    EXPECT_EQ(d.items()[0].field, "cells");
    EXPECT_NE(d.items()[0].message.find("rounded to 4"), std::string::npos);
    EXPECT_TRUE(test::compile_diags(bomb_graph(R"(, "cells": 4.4)", false)).items().empty());
}

}  // namespace
}  // namespace texgraph
