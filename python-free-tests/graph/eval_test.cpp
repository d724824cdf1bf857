// The evaluator: shared results, coordinate-moving inputs, constant folding, order.

#include "graph/eval.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "graph/program.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

std::atomic<int> g_counter_evals{0};

// A registry with the built-in families plus `counter`, which counts its evaluations and
// returns x + 10 y.
NodeRegistry counting_registry() {
    NodeRegistry r;
    register_math_nodes(r);
    register_coords_nodes(r);
    NodeType t;
    t.name = "counter";
    t.group = "test";
    t.description = "x + 10 y, counting evaluations";
    struct Impl final : NodeImpl {
        void eval(EvalContext&, const Block& b, const Value& out) const override {
            ++g_counter_evals;
            for (size_t i = 0; i < b.n; ++i) out.mutable_plane(0)[i] = b.x[i] + 10.0f * b.y[i];
        }
    };
    t.create = [](const NodeArgs&) { return std::make_unique<Impl>(); };
    r.add(std::move(t));
    return r;
}

struct TestBlock {
    float x[64], y[64], z[64];
    Block block(EvalContext& ctx) { return ctx.block(x, y, z, 64); }
    TestBlock() {
        for (int i = 0; i < 64; ++i) {
            x[i] = 0.01f * i;
            y[i] = 0.02f * i;
            z[i] = 0.0f;
        }
    }
};

std::unique_ptr<Program> compile_with(const NodeRegistry& r, const std::string& text) {
    Diagnostics d("t.json");
    auto p = compile_text(text, "t.json", r, d);
    EXPECT_TRUE(p) << d.format();
    return p;
}

TEST(Evaluator, SharedSubgraphIsEvaluatedOncePerBlock) {
    const NodeRegistry r = counting_registry();
    auto p = compile_with(r, R"({"texgraph": 1, "nodes": {
        "c": {"type": "counter"},
        "a": {"type": "add", "a": "c", "b": "c"},
        "m": {"type": "multiply", "a": "a", "b": "c"}},
        "outputs": {"out": "m", "also": "c"}})");
    ASSERT_TRUE(p);
    EvalContext ctx(*p);
    TestBlock tb;
    const Block b = tb.block(ctx);
    g_counter_evals = 0;
    for (const auto& o : p->outputs()) ctx.input(o.source, b);
    EXPECT_EQ(g_counter_evals.load(), 1);
    // A new block evaluates again.
    const Block b2 = tb.block(ctx);
    ctx.input(p->outputs()[0].source, b2);
    EXPECT_EQ(g_counter_evals.load(), 2);
}

TEST(Evaluator, InputAtMovedCoordinatesDoesNotClobberSharedResult) {
    // add(c, transform(c)): c at p and c at p - (1, 0): the first result must survive the
    // second evaluation of the same node.
    const NodeRegistry r = counting_registry();
    auto p = compile_with(r, R"({"texgraph": 1, "tileable": false, "nodes": {
        "c": {"type": "counter"},
        "t": {"type": "transform", "input": "c", "translate": [1, 0, 0]},
        "s": {"type": "add", "a": "c", "b": "t"}},
        "outputs": {"out": "s"}})");
    ASSERT_TRUE(p);
    EvalContext ctx(*p);
    TestBlock tb;
    const Block b = tb.block(ctx);
    const Value v = ctx.input(p->outputs()[0].source, b);
    for (int i = 0; i < 64; ++i) {
        const float c = tb.x[i] + 10 * tb.y[i];
        const float moved = (tb.x[i] - 1.0f) + 10 * tb.y[i];
        EXPECT_FLOAT_EQ(v.plane(0)[i], c + moved) << i;
    }
}

TEST(Evaluator, FoldsConstantSubgraphs) {
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "a": {"type": "add", "a": 1, "b": 2},
        "m": {"type": "multiply", "a": "a", "b": [1, 2, 3]}},
        "outputs": {"out": "m"}})");
    ASSERT_TRUE(p);
    const ProgramOutput& o = p->outputs()[0];
    ASSERT_TRUE(o.source.is_constant());
    EXPECT_EQ(o.type, ValueType::Color);
    EXPECT_FLOAT_EQ(o.source.constant[0], 3.0f);
    EXPECT_FLOAT_EQ(o.source.constant[1], 6.0f);
    EXPECT_FLOAT_EQ(o.source.constant[2], 9.0f);
}

TEST(Evaluator, DoesNotFoldNodesThatDependOnCoordinates) {
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin"},
        "a": {"type": "add", "a": "n", "b": 2}},
        "outputs": {"out": "a"}})");
    ASSERT_TRUE(p);
    EXPECT_FALSE(p->outputs()[0].source.is_constant());
}

TEST(Evaluator, NodesAreInTopologicalOrder) {
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "z": {"type": "add", "a": "y", "b": "x"},
        "y": {"type": "multiply", "a": "x", "b": 2},
        "x": {"type": "perlin"}},
        "outputs": {"out": "z"}})");
    ASSERT_TRUE(p);
    ASSERT_EQ(p->nodes().size(), 3u);
    EXPECT_EQ(p->nodes()[0].id, "x");
    EXPECT_EQ(p->nodes()[1].id, "y");
    EXPECT_EQ(p->nodes()[2].id, "z");
}

TEST(Evaluator, FloatInputsBroadcastIntoColours) {
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "x": {"type": "position", "axis": "x"},
        "c": {"type": "multiply", "a": "x", "b": [1, 2, 4]}},
        "outputs": {"out": "c"}})");
    ASSERT_TRUE(p);
    EvalContext ctx(*p);
    TestBlock tb;
    const Value v = ctx.input(p->outputs()[0].source, tb.block(ctx));
    ASSERT_EQ(v.channels(), 3);
    for (int i = 0; i < 64; ++i) {
        EXPECT_FLOAT_EQ(v.plane(0)[i], tb.x[i]);
        EXPECT_FLOAT_EQ(v.plane(1)[i], 2 * tb.x[i]);
        EXPECT_FLOAT_EQ(v.plane(2)[i], 4 * tb.x[i]);
    }
}

TEST(Evaluator, TransformMovesTheTexture) {
    // Translating by t shows the input at p - t; scaling by s at pivot + (p - pivot) / s;
    // a quarter turn about z at the rotated point.
    auto p = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "pos": {"type": "position"},
        "t": {"type": "transform", "input": "pos", "translate": [0.25, 0, 0], "scale": [0.5, 2, 1],
              "rotate": [0, 0, 90], "pivot": [0, 0, 0]}},
        "outputs": {"out": "t"}})");
    ASSERT_TRUE(p);
    EvalContext ctx(*p);
    TestBlock tb;
    const Value v = ctx.input(p->outputs()[0].source, tb.block(ctx));
    for (int i = 0; i < 64; ++i) {
        // q = R^-1 (p - t), then / s. R^-1 for +90 deg: (x, y) -> (y, -x).
        const float qx = tb.x[i] - 0.25f, qy = tb.y[i];
        EXPECT_NEAR(v.plane(0)[i], qy / 0.5f, 1e-6);
        EXPECT_NEAR(v.plane(1)[i], -qx / 2.0f, 1e-6);
        EXPECT_NEAR(v.plane(2)[i], 0.0f, 1e-6);
    }
}

}  // namespace
}  // namespace texgraph
