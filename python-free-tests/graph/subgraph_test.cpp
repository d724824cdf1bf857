// Sub-graph nodes (`"type": "graph"`): another graph file used as a node. Its nodes are
// inlined with prefixed ids; its parameters are the node's fields; its outputs the node's.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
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
                  ": error: node 'rock' (graph): field 'scael' is not a parameter or an input of sub-graph " +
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

// A sub-graph with inputs: `mask` (a float, 0.5 unless connected), `tint` (a colour) and
// `pattern` (a float whose default is a node of the file).
const char* const kMasked = R"({
  "texgraph": 1,
  "inputs": {
    "mask": {"type": "float", "default": 0.5, "description": "Scales the noise."},
    "tint": {"type": "color", "default": [1, 0.5, 0.25]},
    "pattern": {"type": "float", "default": "ramp"}
  },
  "nodes": {
    "x": {"type": "perlin", "frequency": 3},
    "m": {"type": "multiply", "a": "x", "b": "mask"},
    "m2": {"type": "abs", "input": "m"},
    "c": {"type": "multiply", "a": "m", "b": "tint"},
    "ramp": {"type": "gradient"},
    "p": {"type": "multiply", "a": "x", "b": "pattern"},
    "f": {"type": "fbm", "input": "mask", "octaves": 3}
  },
  "outputs": {"m": "m", "m2": "m2", "c": "c", "p": "p", "f": "f", "tint": "tint"}
})";

class SubGraphInputs : public ::testing::Test {
protected:
    void SetUp() override {
        dir = test::temp_dir();
        write(dir / "masked.json", kMasked);
    }
    /// The seed the perlin node `x` of sub-graph node `s` gets.
    static std::string x_seed() { return std::to_string(derive_seed(derive_seed(0, "s", 0), "x", 0)); }
    /// Compiles the graph with sub-graph node `s` (fields `fields`) and outputs `outputs`.
    std::unique_ptr<Program> with_s(const std::string& fields, const std::string& outputs) {
        return compile_ok_at(dir / "main.json", R"({"texgraph": 1, "nodes": {
      "noise1": {"type": "perlin", "frequency": 5, "seed": 2},
      "s": {"type": "graph", "path": "masked.json")" +
                                                    fields + R"(}},
    "outputs": )" + outputs + "}");
    }
    fs::path dir;
};

TEST_F(SubGraphInputs, AConnectedInputIsTheNodeItNames) {
    const auto p = with_s(R"(, "mask": "noise1")", R"({"m": "s:m", "f": "s:f"})");
    // The same graph written out: x * noise1, and an fBm of noise1 (whose octaves ask for
    // noise1 at other tiling periods, through the input).
    const auto q = test::compile_ok(R"({"texgraph": 1, "nodes": {
      "noise1": {"type": "perlin", "frequency": 5, "seed": 2},
      "x": {"type": "perlin", "frequency": 3, "seed": )" +
                                    x_seed() + R"(},
      "m": {"type": "multiply", "a": "x", "b": "noise1"},
      "f": {"type": "fbm", "input": "noise1", "octaves": 3}},
    "outputs": {"m": "m", "f": "f"}})");
    ASSERT_TRUE(p && q);
    EXPECT_TRUE(same_bits(values(*p, 0), values(*q, 0)));
    EXPECT_TRUE(same_bits(values(*p, 1), values(*q, 1)));
    // The input is no node of the program: its consumers read noise1 directly.
    std::vector<std::string> ids;
    for (const auto& n : p->nodes()) ids.push_back(n.id);
    EXPECT_EQ(ids, (std::vector<std::string>{"noise1", "s/x", "s/m", "s/f"}));
    // And in a 2D (planar) bake too.
    static const test::Points pts = test::random_points(300, 0.0f, 1.0f, 9);
    EXPECT_TRUE(same_bits(test::eval_channels(*p, pts, true, 1), test::eval_channels(*q, pts, true, 1)));
}

TEST_F(SubGraphInputs, AnUnconnectedInputIsItsDefault) {
    const auto p = with_s("", R"({"m": "s:m", "p": "s:p", "c": "s:c", "t": "s:tint", "n": "noise1"})");
    const auto q = test::compile_ok(R"({"texgraph": 1, "nodes": {
      "x": {"type": "perlin", "frequency": 3, "seed": )" +
                                    x_seed() + R"(},
      "m": {"type": "multiply", "a": "x", "b": 0.5},
      "ramp": {"type": "gradient"},
      "p": {"type": "multiply", "a": "x", "b": "ramp"},
      "c": {"type": "multiply", "a": "m", "b": [1, 0.5, 0.25]},
      "t": {"type": "constant", "value": [1, 0.5, 0.25]}},
    "outputs": {"m": "m", "p": "p", "c": "c", "t": "t"}})");
    ASSERT_TRUE(p && q);
    for (size_t o = 0; o < 4; ++o) EXPECT_TRUE(same_bits(values(*p, o), values(*q, o))) << o;
    EXPECT_EQ(p->outputs()[3].type, ValueType::Color);
    EXPECT_TRUE(p->outputs()[3].source.is_constant());
}

TEST_F(SubGraphInputs, AFloatConnectedToAColourInputBroadcasts) {
    const auto p = with_s(R"(, "tint": "noise1")", R"({"c": "s:c", "t": "s:tint", "n": "noise1"})");
    ASSERT_TRUE(p);
    EXPECT_EQ(p->outputs()[0].type, ValueType::Color);
    EXPECT_EQ(p->outputs()[1].type, ValueType::Color);
    const auto q = test::compile_ok(R"({"texgraph": 1, "nodes": {
      "noise1": {"type": "perlin", "frequency": 5, "seed": 2}},
    "outputs": {"n": "noise1"}})");
    ASSERT_TRUE(q);
    const auto c = values(*p, 0), t = values(*p, 1), n = values(*p, 2), ref = values(*q, 0);
    ASSERT_EQ(c.size(), 3u);
    ASSERT_EQ(t.size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits({t[k]}, ref)) << k;  // the grey of noise1
    EXPECT_TRUE(same_bits(n, ref));
    // c = (x * 0.5) * noise1 in every channel.
    const auto x = test::compile_ok(R"({"texgraph": 1, "nodes": {
      "noise1": {"type": "perlin", "frequency": 5, "seed": 2},
      "x": {"type": "perlin", "frequency": 3, "seed": )" +
                                    x_seed() + R"(},
      "m": {"type": "multiply", "a": "x", "b": 0.5},
      "c": {"type": "multiply", "a": "m", "b": "noise1"}},
    "outputs": {"c": "c"}})");
    ASSERT_TRUE(x);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits({c[k]}, values(*x, 0))) << k;
}

TEST_F(SubGraphInputs, ConstantsAndParametersSetInputs) {
    const auto p = compile_ok_at(dir / "main.json", R"({"texgraph": 1,
    "parameters": {"k": {"type": "float", "default": 0.25}},
    "nodes": {"s": {"type": "graph", "path": "masked.json", "mask": "$k", "tint": [0.2, 0.4, 0.6]}},
    "outputs": {"m": "s:m", "c": "s:c"}})");
    const auto q = test::compile_ok(R"({"texgraph": 1, "nodes": {
      "x": {"type": "perlin", "frequency": 3, "seed": )" +
                                    x_seed() + R"(},
      "m": {"type": "multiply", "a": "x", "b": 0.25},
      "c": {"type": "multiply", "a": "m", "b": [0.2, 0.4, 0.6]}},
    "outputs": {"m": "m", "c": "c"}})");
    ASSERT_TRUE(p && q);
    EXPECT_TRUE(same_bits(values(*p, 0), values(*q, 0)));
    EXPECT_TRUE(same_bits(values(*p, 1), values(*q, 1)));
}

TEST_F(SubGraphInputs, FieldErrorsNameTheNodeAndField) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "noise1": {"type": "perlin"},
    "col": {"type": "constant", "value": [1, 0, 0]},
    "a": {"type": "graph", "path": "masked.json", "mkas": "noise1"},
    "b": {"type": "graph", "path": "masked.json", "mask": "col"},
    "c": {"type": "graph", "path": "masked.json", "mask": [1, 0, 0]},
    "d": {"type": "graph", "path": "masked.json", "mask": "nosie1"},
    "e": {"type": "graph", "path": "masked.json", "mask": "a/x"}},
  "outputs": {"a": "a", "b": "b", "c": "c", "d": "d", "e": "e"}})";
    const fs::path main = dir / "main.json";
    const std::string m = main.string() + ":";
    const std::string e = errors_at(main, text);
    const std::vector<std::string> expected = {
        m + at(text, "\"mkas\"") +
            ": error: node 'a' (graph): field 'mkas' is not a parameter or an input of "
            "sub-graph " +
            (dir / "masked.json").string() + " (did you mean 'mask'?)\n",
        m + at(text, "[1, 0, 0]}", 1) +
            ": error: node 'c' (graph): field 'mask' expects a float (a number or a node id), got a colour "
            "[r, g, b]\n",
        m + at(text, "\"nosie1\"") +
            ": error: node 'd' (graph): field 'mask' refers to unknown node 'nosie1' (did you mean "
            "'noise1'?)\n",
        m + at(text, "\"a/x\"") + ": error: node 'e' (graph): field 'mask' refers to unknown node 'a/x'",
        m + at(text, "\"col\"}") +
            ": error: node 'b' (graph): field 'mask' expects a float, but node 'col' (constant) gives a "
            "color; "
            "convert it with a 'luminance' node\n"};
    for (const auto& line : expected) EXPECT_NE(e.find(line), std::string::npos) << line << "\nin:\n" << e;
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 5) << e;
}

TEST_F(SubGraphInputs, CyclesThroughAnInputAreReportedInTheIncludingFile) {
    // s:m2 = abs(x * mask), and mask = t = s:m2 + 1: the cycle closes inside masked.json,
    // but it is the including graph's connection that makes it.
    const std::string text = R"({"texgraph": 1, "nodes": {
    "s": {"type": "graph", "path": "masked.json", "mask": "t"},
    "t": {"type": "add", "a": "s:m2", "b": 1}},
  "outputs": {"o": "t"}})";
    const fs::path main = dir / "main.json";
    EXPECT_EQ(errors_at(main, text),
              main.string() + ":" + at(text, "\"t\"}") +
                  ": error: node 's' (graph): field 'mask' makes a cycle: t -> s/m2 -> "
                  "s/m -> s/mask -> t\n");
}

TEST_F(SubGraphInputs, DeclarationsAreChecked) {
    const std::string text = R"({"texgraph": 1,
  "parameters": {"gain": {"type": "float", "default": 1}},
  "inputs": {
    "a": {"type": "vector", "default": 0},
    "b": {"type": "float"},
    "c": {"type": "float", "default": [1, 0, 0]},
    "gain": {"type": "float", "default": 0},
    "n": {"type": "float", "default": 0},
    "d": {"type": "color", "default": "nowhere", "descripton": "x"}
  },
  "nodes": {"n": {"type": "multiply", "a": 2, "b": "$gain"}},
  "outputs": {"o": "n"}})";
    const std::string e = errors_at(dir / "in.json", text);
    const std::string f = (dir / "in.json").string() + ":";
    EXPECT_EQ(e,
              f + at(text, "\"vector\"") +
                  ": error: input 'a': \"type\" must be \"float\" or \"color\", got \"vector\"\n" + f +
                  at(text, "{\"type\": \"float\"}") +
                  ": error: input 'b': has no \"default\" (a constant, or the id of a node of this file, "
                  "used when the input is not connected)\n" +
                  f + at(text, "[1, 0, 0]") +
                  ": error: input 'c': \"default\" must be a number (within the float range) or the id of a "
                  "node of this file, got a colour [r, g, b] for a float input\n" +
                  f + at(text, "\"gain\": {\"type\": \"float\", \"default\": 0}") +
                  ": error: input 'gain' has the name of a parameter (both are fields of a graph node "
                  "using this file)\n" +
                  f + at(text, "\"descripton\"") +
                  ": error: input 'd': unknown key \"descripton\" (did you mean 'description'?)\n" + f +
                  at(text, "\"n\": {\"type\": \"float\"") +
                  ": error: input 'n' has the id of node 'n' (connections name inputs as they name nodes, "
                  "so the two must differ)\n");
    // A default node that uses the input makes a cycle, reported at the default; one that names
    // no node is an unknown node.
    const std::string cyclic = R"({"texgraph": 1,
  "inputs": {"e": {"type": "color", "default": "n"}},
  "nodes": {"n": {"type": "multiply", "a": "e", "b": 1}},
  "outputs": {"o": "n"}})";
    EXPECT_EQ(
        errors_at(dir / "in.json", cyclic),
        f + at(cyclic, "\"n\"}") + ": error: node 'e' (input): field 'default' makes a cycle: n -> e -> n\n");
    const std::string nowhere = R"({"texgraph": 1,
  "inputs": {"e": {"type": "color", "default": "nn"}},
  "nodes": {"n": {"type": "multiply", "a": "e", "b": 1}},
  "outputs": {"o": "n"}})";
    EXPECT_EQ(
        errors_at(dir / "in.json", nowhere),
        f + at(nowhere, "\"nn\"") +
            ": error: node 'e' (input): field 'default' refers to unknown node 'nn' (did you mean 'n'?)\n");
}

TEST_F(SubGraphInputs, AnInputNothingReadsIsAWarning) {
    const std::string text = R"({"texgraph": 1,
  "inputs": {"spare": {"type": "float", "default": 1}, "out": {"type": "float", "default": 2}},
  "nodes": {"n": {"type": "perlin"}},
  "outputs": {"o": "n", "p": "out"}})";
    const fs::path path = dir / "in.json";
    Diagnostics diags(path.string());
    ASSERT_TRUE(compile_at(path, text, diags)) << diags.format();
    EXPECT_EQ(diags.format(), path.string() + ":" + at(text, "\"spare\"") +
                                  ": warning: input 'spare' is not used by any node or output\n");
}

TEST_F(SubGraphInputs, AGraphWithInputsBakesOnItsOwnWithTheDefaults) {
    const auto p = compile_ok_at(dir / "masked.json", kMasked);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->outputs().size(), 6u);
    const auto q = test::compile_ok(R"({"texgraph": 1, "nodes": {
      "x": {"type": "perlin", "frequency": 3},
      "m": {"type": "multiply", "a": "x", "b": 0.5}},
    "outputs": {"m": "m"}})");
    ASSERT_TRUE(q);
    EXPECT_TRUE(same_bits(values(*p, 0), values(*q, 0)));
}

TEST_F(SubGraph, OutputsNameTheFilesOwnNodesNotInlinedOnes) {
    const std::string text = R"({"texgraph": 1, "nodes": {
    "rock": {"type": "graph", "path": "parts/rock.json"}},
  "outputs": {"x": "rock/n", "y": "rokc", "z": "rock:heigth"}})";
    const fs::path main = dir / "main.json";
    const std::string m = main.string() + ":";
    EXPECT_EQ(
        errors_at(main, text),
        m + at(text, "\"rock/n\"") +
            ": error: output 'x' refers to unknown node 'rock/n': the nodes of sub-graph node 'rock' are "
            "not the graph's; name one of its outputs ('rock:main', 'rock:height')\n" +
            m + at(text, "\"rokc\"") +
            ": error: output 'y' refers to unknown node 'rokc' (did you mean 'rock'?)\n" + m +
            at(text, "\"rock:heigth\"") +
            ": error: output 'z' refers to unknown node 'rock:heigth' (did you mean 'rock:height'?)\n");
}

TEST(SubGraphSample, WeatheredPaintCompilesCleanly) {
    const fs::path sample = fs::path(test::source_dir()) / "samples" / "subgraphs" / "weathered_paint.json";
    Diagnostics diags(sample.string());
    std::ifstream in(sample);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(text.empty()) << sample;
    const auto p = compile_at(sample, text, diags);
    ASSERT_TRUE(p) << diags.format();
    EXPECT_TRUE(diags.items().empty()) << diags.format();
}

}  // namespace
}  // namespace texgraph
