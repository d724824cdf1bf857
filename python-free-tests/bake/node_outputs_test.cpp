// `texgraph bake --node ID` (lib/bake/node_outputs.hpp): any node's result baked as an output,
// the same values as an output declared for it; an id that is no node is an error naming it.

#include "bake/node_outputs.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::quote;

const char* const kGraph = R"({"texgraph": 1,
  "nodes": {
    "base": {"type": "perlin", "frequency": 4, "seed": 3},
    "turb": {"type": "turbulence", "input": "base", "octaves": 3},
    "tint": {"type": "ramp", "input": "turb", "stops": [[0, [0.1, 0.2, 0.3]], [1, [0.9, 0.8, 0.7]]]}
  },
  "outputs": {"albedo": {"node": "tint", "color_space": "srgb"}}})";

struct Run {
    int status = -1;
    std::string output;
};

Run texgraph(const std::string& args) {
    Run r;
    r.status = test::run_command(quote(test::texgraph_binary()) + " " + args, &r.output);
    return r;
}

using test::identical;
using test::read_ok;

GraphFile parse_ok(const std::string& text) {
    Diagnostics diags("g.json");
    auto file = parse_graph(text, "g.json", diags);
    EXPECT_TRUE(file.has_value()) << diags.format();
    return file ? *file : GraphFile{};
}

TEST(NodeOutputs, ListsTheFilesNodesInOrder) {
    EXPECT_EQ(graph_node_ids(parse_ok(kGraph)), (std::vector<std::string>{"base", "turb", "tint"}));
}

TEST(NodeOutputs, MakesOneOutputPerNodeWithTheDeclaredOutputsColourSpace) {
    std::string error;
    const auto copy = with_node_outputs(parse_ok(kGraph), {"turb", "tint"}, error);
    ASSERT_TRUE(copy) << error;
    Diagnostics diags("g.json");
    const auto program = compile(*copy, builtin_nodes(), diags);
    ASSERT_TRUE(program) << diags.format();
    ASSERT_EQ(program->outputs().size(), 2u);
    EXPECT_EQ(program->outputs()[0].name, "turb");
    EXPECT_EQ(program->outputs()[0].color_space, ColorSpace::Linear);
    EXPECT_EQ(program->outputs()[1].name, "tint");
    EXPECT_EQ(program->outputs()[1].color_space, ColorSpace::Srgb);  // from "albedo"
    EXPECT_EQ(program->output("albedo"), nullptr);
    // Only the unused-node warning of "base"... which is used by turb: no warning at all.
    for (const auto& d : diags.items()) EXPECT_FALSE(is_unused_node_warning(d)) << diags.format(d);
}

TEST(NodeOutputs, NamesAMissingNodeAndSuggestsACloseOne) {
    std::string error;
    EXPECT_FALSE(with_node_outputs(parse_ok(kGraph), {"trub"}, error));
    EXPECT_EQ(error, "no node 'trub' (did you mean 'turb'?)");
    EXPECT_FALSE(with_node_outputs(parse_ok(kGraph), {"zzzzzzzz"}, error));
    EXPECT_EQ(error, "no node 'zzzzzzzz'");
}

TEST(CliNode, BakesANodeAsAnOutputDeclaredForItWould) {
    const fs::path dir = test::temp_dir();
    test::write_file(dir / "g.json", kGraph);
    std::string declared = kGraph;
    declared.replace(declared.find("\"outputs\""), std::string::npos, "\"outputs\": {\"t\": \"turb\"}}");
    test::write_file(dir / "declared.json", declared);
    const auto node = texgraph("bake " + quote((dir / "g.json").string()) + " --size 32 --node turb -q -o " +
                               quote((dir / "node.exr").string()) + " --bit-depth float");
    ASSERT_EQ(node.status, 0) << node.output;
    const auto decl = texgraph("bake " + quote((dir / "declared.json").string()) + " --size 32 -q -o " +
                               quote((dir / "declared.exr").string()) + " --bit-depth float");
    ASSERT_EQ(decl.status, 0) << decl.output;
    EXPECT_TRUE(identical(read_ok(dir / "node.exr"), read_ok(dir / "declared.exr")));
    // Unused nodes ("tint") are no warning for a node bake.
    EXPECT_FALSE(contains(node.output, "not used")) << node.output;
}

TEST(CliNode, PlaceholderIsTheNodeId) {
    const fs::path dir = test::temp_dir();
    test::write_file(dir / "g.json", kGraph);
    const auto r = texgraph("bake " + quote((dir / "g.json").string()) + " --size 16 --node base -o " +
                            quote((dir / "{output}.png").string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "base.png")) << r.output;
}

TEST(CliNode, UnknownNodeExitsTwoNamingItAndWritesNothing) {
    const fs::path dir = test::temp_dir();
    const std::string graph = (dir / "g.json").string();
    test::write_file(graph, kGraph);
    const auto r =
        texgraph("bake " + quote(graph) + " --size 16 --node bsae -o " + quote((dir / "o.png").string()));
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(contains(r.output, "--node: " + graph + " has no node 'bsae' (did you mean 'base'?)"))
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "o.png"));
    const auto both = texgraph("bake " + quote(graph) + " --size 16 --node base --output albedo -o " +
                               quote((dir / "o.png").string()));
    EXPECT_EQ(both.status, 2);
    EXPECT_TRUE(contains(both.output, "--node bakes one node; it takes no --output")) << both.output;
    EXPECT_FALSE(fs::exists(dir / "o.png"));
}

TEST(CliNode, CompileErrorsOfTheGraphAreLocatedAsWithoutNode) {
    const fs::path dir = test::temp_dir();
    const std::string graph = (dir / "g.json").string();
    std::string bad = kGraph;
    bad.replace(bad.find("\"octaves\": 3"), 12, "\"octaves\": 40");
    test::write_file(graph, bad);
    const auto r =
        texgraph("bake " + quote(graph) + " --size 16 --node turb -o " + quote((dir / "o.png").string()));
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(contains(r.output, graph + ":4:"));
    EXPECT_TRUE(contains(r.output, "node 'turb' (turbulence): field 'octaves'")) << r.output;
}

}  // namespace
}  // namespace texgraph
