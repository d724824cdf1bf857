// Conformance over every registered node type: metadata complete, defaults in range, finite
// output, determinism across threads, tiles and blocks, seeds, and tiling across the wrap.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// Names of the registered node types that pass `keep`.
template <class F>
std::vector<std::string> node_names(F keep) {
    std::vector<std::string> names;
    for (const auto* t : builtin_nodes().all())
        if (keep(*t)) names.push_back(t->name);
    return names;
}

/// The value given to a required text field: a fixture file for file paths (an image for
/// the image node, a volume for the others).
std::string string_value_for(const NodeType& t, const FieldSpec& f) {
    EXPECT_EQ(f.name, "path") << "give the conformance tests a value for this required string field";
    if (t.name == "image") return test::source_dir() + "/python-free-tests/data/images/rgb8.png";
    return test::source_dir() + "/python-free-tests/data/volume/noise16.vdb";
}

/// The node in a graph with its required inputs fed and its required text fields set by
/// string_value_for (example_graph).
std::string graph_for(const NodeType& t, const std::string& extra = "", bool tileable = true) {
    return example_graph(
        t, [&](const FieldSpec& f) { return string_value_for(t, f); }, extra, tileable);
}

std::unique_ptr<Program> compile_quiet(const std::string& text) {
    Diagnostics d("conformance.json");
    auto p = compile_text(text, "conformance.json", builtin_nodes(), d);
    EXPECT_TRUE(p) << d.format() << text;
    return p;
}

Image bake(const Program& p, int threads, int tile, size_t block, int size = 48) {
    BakeOptions o;
    o.width = size;
    o.height = size;
    o.threads = threads;
    o.tile_size = tile;
    o.block_size = block;
    auto images = bake_2d(p, o);
    return std::move(images.at(0).image);
}

bool same_bits(const Image& a, const Image& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

bool is_snake_case(const std::string& s) {
    if (s.empty() || !(s[0] >= 'a' && s[0] <= 'z')) return false;
    for (char c : s)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
    return true;
}

class NodeConformance : public ::testing::TestWithParam<std::string> {
protected:
    const NodeType& type() const { return *builtin_nodes().find(GetParam()); }
};

TEST_P(NodeConformance, MetadataIsComplete) {
    const NodeType& t = type();
    EXPECT_TRUE(is_snake_case(t.name)) << t.name;
    EXPECT_TRUE(is_snake_case(t.group)) << t.group;
    EXPECT_GT(t.description.size(), 10u);
    EXPECT_TRUE(t.create != nullptr);
    for (const auto& f : t.fields) {
        SCOPED_TRACE(f.name);
        EXPECT_TRUE(is_snake_case(f.name));
        EXPECT_FALSE(f.doc.empty());
        EXPECT_NE(f.name, "type");
        switch (f.kind) {
            case FieldKind::Number:
            case FieldKind::Integer:
            case FieldKind::Bool:
                EXPECT_GE(f.default_value[0], f.min);
                EXPECT_LE(f.default_value[0], f.max);
                if (f.kind == FieldKind::Integer) {
                    EXPECT_EQ(f.default_value[0], std::floor(f.default_value[0]));
                }
                break;
            case FieldKind::Vector:
                for (double v : f.default_value) {
                    EXPECT_GE(v, f.min);
                    EXPECT_LE(v, f.max);
                }
                break;
            case FieldKind::Enum:
                EXPECT_NE(std::find(f.choices.begin(), f.choices.end(), f.default_choice), f.choices.end());
                break;
            case FieldKind::Stops:
                EXPECT_FALSE(f.default_stops.empty());
                break;
            case FieldKind::String:
                break;
            case FieldKind::Input:
                if (f.input_type == InputType::Float) {
                    EXPECT_EQ(f.default_channels, 1);
                }
                break;
        }
    }
}

TEST_P(NodeConformance, DefaultsCompileAndGiveFiniteValues) {
    auto p = compile_quiet(graph_for(type()));
    ASSERT_TRUE(p);
    const Image img = bake(*p, 1, 64, kMaxBlock);
    for (size_t i = 0; i < img.size(); ++i) ASSERT_TRUE(std::isfinite(img.data()[i])) << i;
}

TEST_P(NodeConformance, BitIdenticalAcrossThreadsTilesAndBlocks) {
    auto p = compile_quiet(graph_for(type()));
    ASSERT_TRUE(p);
    const Image a = bake(*p, 1, 64, kMaxBlock);
    EXPECT_TRUE(same_bits(a, bake(*p, 2, 7, 16)));
    EXPECT_TRUE(same_bits(a, bake(*p, 2, 13, 48)));
}

using SeededNodeConformance = NodeConformance;
using TileableNodeConformance = NodeConformance;

TEST_P(SeededNodeConformance, SeedsAreReproducibleAndMatter) {
    auto p1 = compile_quiet(graph_for(type(), ", \"seed\": 11"));
    auto p1b = compile_quiet(graph_for(type(), ", \"seed\": 11"));
    auto p2 = compile_quiet(graph_for(type(), ", \"seed\": 12"));
    ASSERT_TRUE(p1 && p1b && p2);
    const Image a = bake(*p1, 2, 16, kMaxBlock);
    EXPECT_TRUE(same_bits(a, bake(*p1b, 1, 64, kMaxBlock)));
    EXPECT_FALSE(same_bits(a, bake(*p2, 2, 16, kMaxBlock)));
}

TEST_P(TileableNodeConformance, MatchesAcrossTheWrap) {
    auto p = compile_quiet(graph_for(type()));
    ASSERT_TRUE(p);
    // The value at p equals the value at p + (1, 0) and p + (0, 1).
    constexpr size_t n = 64;
    alignas(64) float x[3][n], y[3][n], z[n] = {};
    for (size_t i = 0; i < n; ++i) {
        x[0][i] = 0.013f + 0.0151f * i;
        y[0][i] = 0.977f - 0.0149f * i;
        x[1][i] = x[0][i] + 1.0f;
        y[1][i] = y[0][i];
        x[2][i] = x[0][i];
        y[2][i] = y[0][i] - 1.0f;
    }
    EvalContext ctx(*p);
    std::vector<Value> v;
    std::vector<Block> blocks(3);
    for (int k = 0; k < 3; ++k) {
        blocks[k] = ctx.block(x[k], y[k], z, n);
        blocks[k].z_const = true;
        v.push_back(ctx.input(p->outputs()[0].source, blocks[k]));
    }
    for (int c = 0; c < v[0].channels(); ++c)
        for (size_t i = 0; i < n; ++i) {
            EXPECT_NEAR(v[0].plane(c)[i], v[1].plane(c)[i], 2e-3) << "u wrap, point " << i;
            EXPECT_NEAR(v[0].plane(c)[i], v[2].plane(c)[i], 2e-3) << "v wrap, point " << i;
        }
}

auto param_name = [](const auto& info) { return info.param; };
INSTANTIATE_TEST_SUITE_P(AllNodes, NodeConformance,
                         ::testing::ValuesIn(node_names([](const NodeType&) { return true; })), param_name);
INSTANTIATE_TEST_SUITE_P(AllNodes, SeededNodeConformance,
                         ::testing::ValuesIn(node_names([](const NodeType& t) {
                             return t.field("seed") != nullptr;
                         })),
                         param_name);
INSTANTIATE_TEST_SUITE_P(AllNodes, TileableNodeConformance,
                         ::testing::ValuesIn(node_names([](const NodeType& t) { return t.tileable; })),
                         param_name);

TEST(NodeConformance, TheseListsAreNotEmpty) {
    EXPECT_GE(node_names([](const NodeType& t) { return t.field("seed") != nullptr; }).size(), 1u);
    EXPECT_GE(node_names([](const NodeType& t) { return t.tileable; }).size(), 10u);
}

}  // namespace
}  // namespace texgraph
