// Sub-graph nodes (`"type": "graph"`): another graph file used as a node. Its nodes are
// inlined with prefixed ids; its parameters are the node's fields; its outputs the node's.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "graph/parameters.hpp"
#include "graph/program.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

/// Compiles `text` as if it were the file `path` (sub-graph paths resolve against its folder).
std::unique_ptr<Program> compile_at(const fs::path& path, const std::string& text, Diagnostics& diags,
                                    const CompileOptions& options = {}) {
    return compile_text(text, path.string(), builtin_nodes(), diags, options);
}

std::unique_ptr<Program> compile_ok_at(const fs::path& path, const std::string& text,
                                       const CompileOptions& options = {}) {
    Diagnostics diags(path.string());
    auto p = compile_at(path, text, diags, options);
    EXPECT_TRUE(p != nullptr) << diags.format();
    return p;
}

/// The formatted errors.
std::string errors_at(const fs::path& path, const std::string& text, const CompileOptions& options = {}) {
    Diagnostics diags(path.string());
    EXPECT_EQ(compile_at(path, text, diags, options), nullptr);
    std::string s;
    for (const auto& d : diags.items())
        if (d.severity == Severity::Error) s += diags.format(d) + "\n";
    return s;
}

using test::at;

std::vector<std::vector<float>> values(const Program& p, size_t output = 0) {
    static const test::Points pts = test::random_points(300, -1.5f, 2.5f, 5);
    return test::eval_channels(p, pts, false, output);
}

bool same_bits(const std::vector<std::vector<float>>& a, const std::vector<std::vector<float>>& b) {
    if (a.size() != b.size()) return false;
    for (size_t c = 0; c < a.size(); ++c)
        if (a[c].size() != b[c].size() ||
            std::memcmp(a[c].data(), b[c].data(), a[c].size() * sizeof(float)) != 0)
            return false;
    return true;
}

const char* const kRock = R"({
  "texgraph": 1,
  "parameters": {"scale": {"type": "float", "default": 1, "min": 0, "max": 4}},
  "nodes": {
    "n": {"type": "perlin", "frequency": "$scale"},
    "a": {"type": "abs", "input": "n"},
    "spare": {"type": "gradient"}
  },
  "outputs": {"main": "a", "height": "n"}
})";

class SubGraph : public ::testing::Test {
protected:
    void SetUp() override {
        dir = test::temp_dir();
        write(dir / "parts" / "rock.json", kRock);
    }
    fs::path dir;
};

TEST_F(SubGraph, InlinesTheFileWithItsParametersAndOutputs) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "rock": {"type": "graph", "path": "parts/rock.json", "scale": 2}},
  "outputs": {"m": "rock", "h": "rock:height"}})";
    const auto p = compile_ok_at(dir / "main.json", text);
    ASSERT_TRUE(p);
    // The same nodes written out: the sub-graph's seed comes from the node's id, its
    // nodes' seeds from that and their own ids.
    const uint32_t seed = derive_seed(derive_seed(0, "rock", 0), "n", 0);
    const std::string inlined = R"({"texgraph": 1, "nodes": {
    "n": {"type": "perlin", "frequency": 2, "seed": )" +
                                std::to_string(seed) +
                                R"(}, "a": {"type": "abs", "input": "n"}},
  "outputs": {"m": "a", "h": "n"}})";
    const auto q = test::compile_ok(inlined);
    ASSERT_TRUE(q);
    EXPECT_TRUE(same_bits(values(*p, 0), values(*q, 0)));
    EXPECT_TRUE(same_bits(values(*p, 1), values(*q, 1)));
    std::vector<std::string> ids;
    for (const auto& n : p->nodes()) ids.push_back(n.id);
    EXPECT_EQ(ids, (std::vector<std::string>{"rock/n", "rock/a"}));
    const std::string rock = (dir / "parts" / "rock.json").string();
    EXPECT_EQ(p->nodes()[0].file, rock);
    ASSERT_EQ(p->input_files().size(), 1u);
    EXPECT_EQ(p->input_files()[0].path, rock);
    EXPECT_EQ(p->input_files()[0].node, "rock");
}

TEST_F(SubGraph, TwoNodesOfOneFileDifferUnlessGivenTheSameSeed) {
    auto graph = [](const std::string& seeds1, const std::string& seeds2) {
        return R"({"texgraph": 1, "nodes": {
      "r1": {"type": "graph", "path": "parts/rock.json", "scale": 3)" +
               seeds1 + R"(},
      "r2": {"type": "graph", "path": "parts/rock.json", "scale": 3)" +
               seeds2 + R"(}},
    "outputs": {"a": "r1", "b": "r2"}})";
    };
    const auto unseeded = compile_ok_at(dir / "main.json", graph("", ""));
    const auto same = compile_ok_at(dir / "main.json", graph(", \"seed\": 7", ", \"seed\": 7"));
    const auto other = compile_ok_at(dir / "main.json", graph(", \"seed\": 7", ", \"seed\": 8"));
    ASSERT_TRUE(unseeded && same && other);
    EXPECT_FALSE(same_bits(values(*unseeded, 0), values(*unseeded, 1)));
    EXPECT_TRUE(same_bits(values(*same, 0), values(*same, 1)));
    EXPECT_FALSE(same_bits(values(*other, 0), values(*other, 1)));
    // The graph seed reaches into sub-graphs.
    CompileOptions seeded;
    seeded.overrides = {{"seed", "11"}};
    const auto reseeded = compile_ok_at(dir / "main.json", graph(", \"seed\": 7", ", \"seed\": 7"), seeded);
    EXPECT_FALSE(same_bits(values(*same, 0), values(*reseeded, 0)));
}

TEST_F(SubGraph, ParentParametersFlowIntoItsFields) {
    const std::string text = R"({"texgraph": 1,
  "parameters": {"size": {"type": "float", "default": 2, "min": 1, "max": 4}},
  "nodes": {"rock": {"type": "graph", "path": "parts/rock.json", "scale": "$size"}},
  "outputs": {"m": "rock"}})";
    CompileOptions three;
    three.overrides = {{"size", "3"}};
    const auto p = compile_ok_at(dir / "main.json", text, three);
    const auto q = compile_ok_at(dir / "main.json", R"({"texgraph": 1,
  "nodes": {"rock": {"type": "graph", "path": "parts/rock.json", "scale": 3}}, "outputs": {"m": "rock"}})");
    ASSERT_TRUE(p && q);
    EXPECT_TRUE(same_bits(values(*p), values(*q)));
}

TEST_F(SubGraph, FieldsAreCheckedAgainstTheParameters) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "rock": {"type": "graph", "path": "parts/rock.json", "scale": 5, "scael": 1}},
  "outputs": {"m": "rock"}})";
    const fs::path main = dir / "main.json";
    EXPECT_EQ(errors_at(main, text),
              main.string() + ":" + at(text, "5,") +
                  ": error: node 'rock' (graph): field 'scale' must be a number in [0, 4], got 5\n" +
                  main.string() + ":" + at(text, "\"scael\"") +
                  ": error: node 'rock' (graph): field 'scael' is not a parameter of " + "sub-graph " +
                  (dir / "parts" / "rock.json").string() + " (did you mean 'scale'?)\n");
}

TEST_F(SubGraph, ErrorsInsideTheFileNameTheFileOnce) {
    const std::string bad = R"({"texgraph": 1, "nodes": {
  "n": {"type": "perlin", "octaves": 3}}, "outputs": {"o": "n"}})";
    write(dir / "bad.json", bad);
    const std::string text = R"({"texgraph": 1, "nodes": {
    "one": {"type": "graph", "path": "bad.json"},
    "two": {"type": "graph", "path": "bad.json"}},
  "outputs": {"a": "one", "b": "two"}})";
    const fs::path main = dir / "main.json";
    const std::string sub = (dir / "bad.json").string();
    EXPECT_EQ(errors_at(main, text),
              sub + ":" + at(bad, "\"octaves\"") +
                  ": error: node 'n' (perlin): field 'octaves' is not a field of 'perlin'\n" + main.string() +
                  ":" + at(text, "\"bad.json\"") + ": error: node 'one' (graph): field 'path' sub-graph " +
                  sub + " has errors (reported with its file name)\n" + main.string() + ":" +
                  at(text, "\"bad.json\"}}") + ": error: node 'two' (graph): field 'path' sub-graph " + sub +
                  " has errors (reported with its file name)\n");
}

TEST_F(SubGraph, CyclesAcrossFilesShowTheChain) {
    write(dir / "b.json", R"({"texgraph": 1, "nodes": {
  "back": {"type": "graph", "path": "a.json"}}, "outputs": {"o": "back"}})");
    const std::string a = R"({"texgraph": 1, "nodes": {"b": {"type": "graph", "path": "b.json"}},
  "outputs": {"o": "b"}})";
    write(dir / "a.json", a);
    const std::string da = (dir / "a.json").string(), db = (dir / "b.json").string();
    EXPECT_EQ(errors_at(dir / "a.json", a),
              db + ":2:37: error: node 'back' (graph): field 'path' makes a cycle of sub-graphs: " + da +
                  " -> " + db + " -> " + da + "\n" + da + ":" + at(a, "\"b.json\"") +
                  ": error: node 'b' (graph): field 'path' sub-graph " + db +
                  " has errors (reported with its file name)\n");
    const std::string self = R"({"texgraph": 1, "nodes": {"me": {"type": "graph", "path": "./self.json"}},
  "outputs": {"o": "me"}})";
    write(dir / "self.json", self);
    const std::string ds = (dir / "self.json").string();
    EXPECT_EQ(errors_at(dir / "self.json", self),
              ds + ":" + at(self, "\"./self.json\"") +
                  ": error: node 'me' (graph): field 'path' makes a cycle of "
                  "sub-graphs: " +
                  ds + " -> " + ds + "\n");
}

TEST_F(SubGraph, NestingDepthIsBounded) {
    // d0 uses d1 uses ... d9, each a different file.
    auto file = [](int i) {
        return i == 9 ? std::string(
                            R"({"texgraph": 1, "nodes": {"n": {"type": "perlin"}}, "outputs": {"o": "n"}})")
                      : R"({"texgraph": 1, "nodes": {"n": {"type": "graph", "path": "d)" +
                            std::to_string(i + 1) + R"(.json"}}, "outputs": {"o": "n"}})";
    };
    for (int i = 0; i < 10; ++i) write(dir / ("d" + std::to_string(i) + ".json"), file(i));
    const std::string top = R"({"texgraph": 1, "nodes": {"n": {"type": "graph", "path": "d0.json"}},
  "outputs": {"o": "n"}})";
    const std::string e = errors_at(dir / "top.json", top);
    const std::string d7 = (dir / "d7.json").string(), d8 = (dir / "d8.json").string();
    EXPECT_EQ(e.rfind(d7 + ":" + at(file(7), "\"d8.json\"") +
                          ": error: node 'n' (graph): field 'path' nests sub-graphs more than 8 deep: " +
                          (dir / "top.json").string() + " -> ",
                      0),
              0u)
        << e;
    EXPECT_NE(e.find(d8 + "\n"), std::string::npos) << e;
    // A shallower chain compiles.
    CompileOptions deep;
    deep.max_subgraph_depth = 10;
    EXPECT_TRUE(compile_ok_at(dir / "top.json", top, deep));
}

TEST_F(SubGraph, InlinedNodesCountTowardsTheNodeLimit) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "r1": {"type": "graph", "path": "parts/rock.json"},
    "r2": {"type": "graph", "path": "parts/rock.json"},
    "r3": {"type": "graph", "path": "parts/rock.json"}},
  "outputs": {"a": "r1", "b": "r2", "c": "r3"}})";
    CompileOptions small;
    small.max_nodes = 10;  // 3 + 3 x 3 nodes do not fit
    const fs::path main = dir / "main.json";
    EXPECT_EQ(errors_at(main, text, small),
              main.string() + ":" + at(text, "\"parts/rock.json\"}},") +
                  ": error: node 'r3' (graph): field 'path' brings the graph to more than 10 nodes with the "
                  "sub-graphs' nodes (sub-graph " +
                  (dir / "parts" / "rock.json").string() + " has 3)\n");
    small.max_nodes = 12;
    EXPECT_TRUE(compile_ok_at(main, text, small));
}

TEST_F(SubGraph, MissingOrInvalidFilesAreLocatedOnThePath) {
    write(dir / "broken.json", "{\"texgraph\": 1,\n  \"nodes\": {]}");
    const std::string text = R"({"texgraph": 1, "nodes": {
    "gone": {"type": "graph", "path": "nope.json"},
    "broken": {"type": "graph", "path": "broken.json"},
    "folder": {"type": "graph", "path": "parts"},
    "nopath": {"type": "graph"}},
  "outputs": {"a": "gone", "b": "broken", "c": "folder", "d": "nopath"}})";
    const fs::path main = dir / "main.json";
    const std::string m = main.string() + ":";
    const std::string broken = (dir / "broken.json").string();
    EXPECT_EQ(
        errors_at(main, text),
        m + at(text, "\"nope.json\"") + ": error: node 'gone' (graph): field 'path' cannot load sub-graph " +
            (dir / "nope.json").string() + ": no such file\n" + m + at(text, "\"broken.json\"") +
            ": error: node 'broken' (graph): field 'path' cannot load sub-graph " + broken + ": " + broken +
            ":2:13: expected a string key, got ']'\n" + m + at(text, "\"parts\"") +
            ": error: node 'folder' (graph): field 'path' cannot load sub-graph " + (dir / "parts").string() +
            ": not a regular file\n" + m + at(text, "{\"type\": \"graph\"}") +
            ": error: node 'nopath' (graph): field 'path' is required (the sub-graph's file, relative to "
            "this "
            "file)\n");
}

TEST_F(SubGraph, OversizedFilesAreRefusedBeforeParsing) {
    {
        std::ofstream big(dir / "big.json", std::ios::binary);
        big << "{\"texgraph\": 1, \"description\": \"" << std::string((size_t{16} << 20) + 1, 'x') << "\"}";
    }
    const std::string text = R"({"texgraph": 1, "nodes": {"b": {"type": "graph", "path": "big.json"}},
  "outputs": {"o": "b"}})";
    const fs::path main = dir / "main.json";
    EXPECT_EQ(errors_at(main, text), main.string() + ":" + at(text, "\"big.json\"") +
                                         ": error: node 'b' (graph): field 'path' cannot load sub-graph " +
                                         (dir / "big.json").string() + ": larger than 16 MiB\n");
}

TEST_F(SubGraph, UnknownOutputsAreErrorsWithSuggestions) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "rock": {"type": "graph", "path": "parts/rock.json"},
    "n": {"type": "perlin"},
    "x": {"type": "add", "a": "rock:heigth", "b": "n:height"}},
  "outputs": {"x": "x"}})";
    const fs::path main = dir / "main.json";
    EXPECT_EQ(
        errors_at(main, text),
        main.string() + ":" + at(text, "\"rock:heigth\"") +
            ": error: node 'x' (add): field 'a' refers to output 'heigth' of node 'rock', whose sub-graph "
            "has "
            "no such output (did you mean 'height'?) (it has: main, height)\n" +
            main.string() + ":" + at(text, "\"n:height\"") +
            ": error: node 'x' (add): field 'b' refers to 'n:height', but node 'n' is not a sub-graph (only "
            "nodes of type graph have named outputs)\n");
}

TEST_F(SubGraph, InsideNodesCannotBeNamedFromOutside) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "rock": {"type": "graph", "path": "parts/rock.json"},
    "x": {"type": "abs", "input": "rock/n"}},
  "outputs": {"x": "x"}})";
    const std::string e = errors_at(dir / "main.json", text);
    EXPECT_NE(e.find("field 'input' refers to unknown node 'rock/n'"), std::string::npos) << e;
}

TEST_F(SubGraph, OnlyAnUnusedSubGraphNodeIsReportedUnused) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "used": {"type": "graph", "path": "parts/rock.json"},
    "idle": {"type": "graph", "path": "parts/rock.json"}},
  "outputs": {"a": "used"}})";
    const fs::path main = dir / "main.json";
    Diagnostics diags(main.string());
    ASSERT_TRUE(compile_at(main, text, diags)) << diags.format();
    // Not the sub-graph's own unused nodes (`spare`, and `a`'s `height` sibling).
    EXPECT_EQ(diags.format(), main.string() + ":" + at(text, "\"idle\"") +
                                  ": warning: node 'idle' (graph): is not used by any output\n");
}

}  // namespace
}  // namespace texgraph
