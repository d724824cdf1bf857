// Exposed parameters ("$name" references, overrides) and the graph seed: what a reference
// reads, that an override changes exactly the fields using it, where each error points and
// what it says, and how node seeds are derived.

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "graph/parameters.hpp"
#include "graph/program.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// "line:column" of the first `needle` in `text` (1-based, bytes).
using test::at;

std::unique_ptr<Program> compile_with(const std::string& text, std::vector<ParameterOverride> overrides,
                                      Diagnostics& diags) {
    CompileOptions options;
    options.overrides = std::move(overrides);
    options.overrides_origin = "--set";
    return compile_text(text, "test.json", builtin_nodes(), diags, options);
}

std::unique_ptr<Program> compile_ok_with(const std::string& text, std::vector<ParameterOverride> overrides) {
    Diagnostics diags("test.json");
    auto p = compile_with(text, std::move(overrides), diags);
    EXPECT_TRUE(p != nullptr) << diags.format();
    EXPECT_FALSE(diags.has_errors()) << diags.format();
    return p;
}

/// The errors only, formatted, one per line.
std::string errors(const std::string& text, std::vector<ParameterOverride> overrides = {}) {
    Diagnostics diags("test.json");
    EXPECT_EQ(compile_with(text, std::move(overrides), diags), nullptr);
    std::string s;
    for (const auto& d : diags.items())
        if (d.severity == Severity::Error) s += diags.format(d) + "\n";
    return s;
}

const test::Points& points() {
    static const test::Points p = test::random_points(300, -1.5f, 2.5f, 11);
    return p;
}

/// Output `output`'s values at points().
std::vector<std::vector<float>> values(const Program& p, size_t output = 0) {
    return test::eval_channels(p, points(), false, output);
}

bool same_bits(const std::vector<std::vector<float>>& a, const std::vector<std::vector<float>>& b) {
    if (a.size() != b.size()) return false;
    for (size_t c = 0; c < a.size(); ++c)
        if (a[c].size() != b[c].size() ||
            std::memcmp(a[c].data(), b[c].data(), a[c].size() * sizeof(float)) != 0)
            return false;
    return true;
}

size_t output_index(const Program& p, const std::string& name) {
    for (size_t i = 0; i < p.outputs().size(); ++i)
        if (p.outputs()[i].name == name) return i;
    ADD_FAILURE() << "no output " << name;
    return 0;
}

// Three outputs: `rough` uses parameter freq, `tinted` uses tint, `plain` uses neither.
const std::string kGraph = R"({
  "texgraph": 1,
  "parameters": {
    "freq": {"type": "float", "default": 4, "min": 1, "max": 32, "description": "cells"},
    "octaves": {"type": "integer", "default": 3, "min": 1, "max": 8},
    "tint": {"type": "color", "default": [0.8, 0.4, 0.2]},
    "mode": {"type": "enum", "values": ["normal", "multiply", "screen"], "default": "normal"}
  },
  "nodes": {
    "n1": {"type": "perlin", "frequency": "$freq", "seed": 1},
    "rough": {"type": "fbm", "input": "n1", "octaves": "$octaves"},
    "n2": {"type": "perlin", "frequency": 4, "seed": 2},
    "plain": {"type": "fbm", "input": "n2", "octaves": 3},
    "tinted": {"type": "blend", "foreground": "$tint", "background": "plain", "mode": "$mode", "opacity": 0.5}
  },
  "outputs": {"rough": "rough", "plain": "plain", "tinted": "tinted"}
})";

std::string replace(std::string s, const std::string& from, const std::string& to) {
    const size_t p = s.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) s.replace(p, from.size(), to);
    return s;
}

TEST(GraphParameters, ReferencesReadTheDefaults) {
    const auto with_refs = test::compile_ok(kGraph);
    // The same graph with the defaults written in place of the references.
    std::string literal = replace(kGraph, "\"frequency\": \"$freq\"", "\"frequency\": 4");
    literal = replace(literal, "\"octaves\": \"$octaves\"", "\"octaves\": 3");
    literal = replace(literal, "\"$tint\"", "[0.8, 0.4, 0.2]");
    literal = replace(literal, "\"$mode\"", "\"normal\"");
    const auto written = test::compile_ok(literal);
    ASSERT_TRUE(with_refs && written);
    for (size_t o = 0; o < 3; ++o) EXPECT_TRUE(same_bits(values(*with_refs, o), values(*written, o))) << o;
}

TEST(GraphParameters, OverridesChangeExactlyTheFieldsThatUseThem) {
    const auto base = compile_ok_with(kGraph, {});
    const auto freq = compile_ok_with(kGraph, {{"freq", "8"}});
    const auto tint = compile_ok_with(kGraph, {{"tint", "[0.1, 0.9, 0.3]"}, {"mode", "screen"}});
    ASSERT_TRUE(base && freq && tint);
    const size_t rough = output_index(*base, "rough"), plain = output_index(*base, "plain"),
                 tinted = output_index(*base, "tinted");
    // freq: only `rough` moves.
    EXPECT_FALSE(same_bits(values(*base, rough), values(*freq, rough)));
    EXPECT_TRUE(same_bits(values(*base, plain), values(*freq, plain)));
    EXPECT_TRUE(same_bits(values(*base, tinted), values(*freq, tinted)));
    // tint and mode (an enum set from bare text): only `tinted` moves.
    EXPECT_TRUE(same_bits(values(*base, rough), values(*tint, rough)));
    EXPECT_TRUE(same_bits(values(*base, plain), values(*tint, plain)));
    EXPECT_FALSE(same_bits(values(*base, tinted), values(*tint, tinted)));
    // An override is the value written in the file.
    const auto written = test::compile_ok(replace(kGraph, "\"frequency\": \"$freq\"", "\"frequency\": 8"));
    EXPECT_TRUE(same_bits(values(*freq, rough), values(*written, rough)));
    // The compiled nodes: the same types in the same order, whatever the overrides.
    ASSERT_EQ(base->nodes().size(), freq->nodes().size());
    for (size_t i = 0; i < base->nodes().size(); ++i) EXPECT_EQ(base->nodes()[i].id, freq->nodes()[i].id);
}

TEST(GraphParameters, ReferencesInsideArraysReadEachElement) {
    const std::string text = R"({"texgraph": 1,
  "parameters": {"dx": {"type": "float", "default": 0.25}, "dark": {"type": "color", "default": [0.1, 0.2, 0.3]},
                 "edge": {"type": "float", "default": 0.4, "min": 0, "max": 1}},
  "nodes": {"n": {"type": "perlin", "frequency": 4},
            "t": {"type": "transform", "input": "n", "translate": ["$dx", 0, "$dx"]},
            "r": {"type": "ramp", "input": "t", "stops": [[0, "$dark"], ["$edge", 1]]}},
  "outputs": {"r": "r"}})";
    std::string literal = replace(text, "[\"$dx\", 0, \"$dx\"]", "[0.25, 0, 0.25]");
    literal = replace(literal, "[[0, \"$dark\"], [\"$edge\", 1]]", "[[0, [0.1, 0.2, 0.3]], [0.4, 1]]");
    const auto a = test::compile_ok(text);
    const auto b = test::compile_ok(literal);
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(same_bits(values(*a), values(*b)));
}

TEST(GraphParameters, DoubleDollarIsALiteralDollar) {
    const std::string text = R"({"texgraph": 1, "nodes": {"v": {"type": "volume", "path": "$$cloud.vdb"}},
  "outputs": {"d": "v"}})";
    const std::string e = errors(text);
    EXPECT_NE(e.find("$cloud.vdb"), std::string::npos) << e;
    EXPECT_EQ(e.find("$$cloud.vdb"), std::string::npos) << e;
    EXPECT_EQ(e.find("parameter"), std::string::npos) << e;
}

TEST(GraphParameters, UnknownReferenceIsLocatedWithASuggestion) {
    const std::string text = replace(kGraph, "\"octaves\": \"$octaves\"", "\"octaves\": \"$octave\"");
    EXPECT_EQ(errors(text),
              "test.json:" + at(text, "\"$octave\"") +
                  ": error: node 'rough' (fbm): field 'octaves' refers to unknown parameter 'octave' "
                  "(did you mean 'octaves'?)\n");
    const std::string none = R"({"texgraph": 1, "nodes": {"n": {"type": "perlin", "frequency": "$f"}},
  "outputs": {"o": "n"}})";
    EXPECT_EQ(errors(none),
              "test.json:" + at(none, "\"$f\"") +
                  ": error: node 'n' (perlin): field 'frequency' refers to unknown parameter 'f' (the "
                  "graph declares no \"parameters\")\n");
}

TEST(GraphParameters, ParameterOfTheWrongTypeNamesBoth) {
    const std::string text = replace(kGraph, "\"octaves\": \"$octaves\"", "\"octaves\": \"$freq\"");
    EXPECT_EQ(errors(text),
              "test.json:" + at(text, "\"$freq\"", 1) +
                  ": error: node 'rough' (fbm): field 'octaves' takes an integer (a parameter of type "
                  "integer), but parameter 'freq' is a float (declared at test.json:" +
                  at(text, "\"freq\":") + ")\n");
    // A colour cannot drive a float-only input; a string parameter never makes a connection.
    const std::string colour = R"({"texgraph": 1,
  "parameters": {"c": {"type": "color", "default": [1, 0, 0]}, "s": {"type": "string", "default": "n"}},
  "nodes": {"n": {"type": "perlin"}, "l": {"type": "fbm", "input": "n", "gain": "$c"},
            "m": {"type": "abs", "input": "$s"}},
  "outputs": {"l": "l", "m": "m"}})";
    EXPECT_EQ(
        errors(colour),
        "test.json:" + at(colour, "\"$c\"") +
            ": error: node 'l' (fbm): field 'gain' takes a number (a parameter of type float or integer), "
            "but "
            "parameter 'c' is a color (declared at test.json:" +
            at(colour, "\"c\":") +
            ")\n"
            "test.json:" +
            at(colour, "\"$s\"") +
            ": error: node 'm' (abs): field 'input' takes a float or a colour (a parameter of type float, "
            "integer or color), but parameter 's' is a string (declared at test.json:" +
            at(colour, "\"s\":") + ")\n");
}

TEST(GraphParameters, ValueOutsideTheFieldsRangeNamesFieldAndParameter) {
    // octaves' own range is [1, 8]; fbm's field takes [1, 16]; 12 fits the parameter, 20 neither.
    std::string text = replace(kGraph, "\"max\": 8}", "\"max\": 40}");
    EXPECT_EQ(
        errors(text, {{"octaves", "20"}}),
        "test.json:" + at(text, "\"$octaves\"") +
            ": error: node 'rough' (fbm): field 'octaves' must be an integer in [1, 16], got 20 (parameter "
            "'octaves' is 20, set by --set)\n");
    text = replace(text, "\"default\": 3, \"min\": 1", "\"default\": 30, \"min\": 1");
    EXPECT_EQ(errors(text),
              "test.json:" + at(text, "\"$octaves\"") +
                  ": error: node 'rough' (fbm): field 'octaves' must be an integer in [1, 16], got 30 "
                  "(parameter 'octaves' is 30, its default)\n");
}

TEST(GraphParameters, BadDeclarationsAreLocated) {
    const std::string text = R"({"texgraph": 1,
  "parameters": {
    "a": {"type": "flaot", "default": 1},
    "b": {"type": "float", "default": 2, "min": 0, "max": 1},
    "c": {"type": "float", "default": 0.5, "min": 1, "max": 0},
    "seed": {"type": "integer", "default": 1},
    "d": {"type": "enum", "default": "x"},
    "e": {"type": "enum", "values": ["x", "y", "x"], "default": "x"},
    "f": {"type": "bool", "default": true, "mn": 0},
    "g": {"type": "integer", "default": 1.5},
    "h": {"type": "color"},
    "i j": {"type": "bool", "default": true},
    "k": {"type": "bool", "default": true, "max": 1},
    "l": 4
  },
  "nodes": {"n": {"type": "perlin"}}, "outputs": {"o": "n"}})";
    const auto loc = [&](const std::string& needle, int occurrence = 0) {
        return "test.json:" + at(text, needle, occurrence) + ": error: ";
    };
    EXPECT_EQ(
        errors(text),
        loc("\"flaot\"") +
            "parameter 'a': \"type\" must be one of \"float\", \"integer\", \"bool\", \"color\", \"enum\", "
            "\"string\", got \"flaot\" (did you mean 'float'?)\n" +
            loc("2, \"min\"") + "parameter 'b': \"default\" must be a number in [0, 1], got 2\n" +
            loc("1, \"max\": 0") + "parameter 'c': \"min\" (1) must not be above \"max\" (0)\n" +
            loc("\"seed\"") +
            "parameter name 'seed' is reserved (\"seed\" is the graph's top-level seed, which --set seed=N "
            "sets; \"type\" and \"path\" are fields of a graph node)\n" +
            loc("{\"type\": \"enum\", \"default\"") +
            "parameter 'd': an enum needs \"values\": [\"a\", \"b\", ...]\n" + loc("\"x\"]") +
            "parameter 'e': \"values\" lists \"x\" twice\n" + loc("\"mn\"") +
            "parameter 'f': unknown key \"mn\" (did you mean 'min'?)\n" + loc("1.5") +
            "parameter 'g': \"default\" must be an integer, got 1.5\n" + loc("{\"type\": \"color\"}") +
            "parameter 'h': has no \"default\"\n" + loc("\"i j\"") +
            "invalid parameter name \"i j\": use letters, digits and '_'\n" + loc("\"max\": 1}", 1) +
            "parameter 'k': \"max\" applies to float and integer parameters, not bool\n" + loc("4\n") +
            "parameter 'l': must be an object {\"type\": ..., \"default\": ...}, got 4\n");
}

TEST(GraphParameters, BadOverridesAreErrors) {
    EXPECT_EQ(
        errors(kGraph, {{"freqs", "8"}}),
        "test.json: error: --set freqs=8: the graph has no parameter 'freqs' (did you mean 'freq'?); it has "
        "freq, octaves, tint, mode (and seed=N sets the graph seed)\n");
    EXPECT_EQ(
        errors(kGraph, {{"freq", "eight"}}),
        "test.json: error: --set freq=eight: parameter 'freq' must be a number in [1, 32], got 'eight'\n");
    EXPECT_EQ(errors(kGraph, {{"freq", "64"}}),
              "test.json: error: --set freq=64: parameter 'freq' must be a number in [1, 32], got 64\n");
    EXPECT_EQ(
        errors(kGraph, {{"octaves", "2.5"}}),
        "test.json: error: --set octaves=2.5: parameter 'octaves' must be an integer in [1, 8], got 2.5\n");
    EXPECT_EQ(errors(kGraph, {{"tint", "0.5"}}),
              "test.json: error: --set tint=0.5: parameter 'tint' must be a colour [r, g, b], got 0.5\n");
    EXPECT_EQ(errors(kGraph, {{"mode", "scren"}}),
              "test.json: error: --set mode=scren: parameter 'mode' must be one of \"normal\", \"multiply\", "
              "\"screen\", got \"scren\" (did you mean 'screen'?)\n");
    EXPECT_EQ(errors(kGraph, {{"freq", "2"}, {"freq", "3"}}),
              "test.json: error: --set freq=3: 'freq' is set more than once\n");
    EXPECT_EQ(
        errors(kGraph, {{"seed", "-3"}}),
        "test.json: error: --set seed=-3: the graph seed must be an integer in [0, 2147483647], got '-3'\n");
    // Quoted JSON text works for enums too.
    EXPECT_TRUE(compile_ok_with(kGraph, {{"mode", "\"multiply\""}}));
}

TEST(GraphParameters, UnusedParameterIsAWarning) {
    const std::string text = R"({"texgraph": 1, "parameters": {"spare": {"type": "bool", "default": false}},
  "nodes": {"n": {"type": "perlin"}}, "outputs": {"o": "n"}})";
    const Diagnostics d = test::compile_diags(text);
    EXPECT_EQ(d.format(), "test.json:" + at(text, "\"spare\"") +
                              ": warning: parameter 'spare' is not used by any field\n");
}

// --- Seeds --------------------------------------------------------------------------------

const std::string kSeeded = R"({
  "texgraph": 1,
  "seed": 5,
  "nodes": {
    "a": {"type": "perlin", "frequency": 4},
    "b": {"type": "perlin", "frequency": 4},
    "c": {"type": "value", "frequency": 4, "seed": 9},
    "g": {"type": "gradient"}
  },
  "outputs": {"a": "a", "b": "b", "c": "c", "g": "g"}
})";

TEST(GraphSeed, WithoutASeedKeyNodeSeedsAreUsedAsWritten) {
    const auto derived = test::compile_ok(replace(kSeeded, "\"seed\": 5,", ""));
    const auto written =
        test::compile_ok(R"({"texgraph": 1, "nodes": {"a": {"type": "perlin", "frequency": 4}},
      "outputs": {"a": "a"}})");
    ASSERT_TRUE(derived && written);
    EXPECT_TRUE(same_bits(values(*derived, 0), values(*written, 0)));
    // Nodes a and b, both seed 0: the same noise, as before graph seeds existed.
    EXPECT_TRUE(same_bits(values(*derived, 0), values(*derived, 1)));
}

TEST(GraphSeed, NodeSeedsComeFromTheGraphSeedTheIdAndTheOwnSeed) {
    const auto p = test::compile_ok(kSeeded);
    ASSERT_TRUE(p);
    // a and b differ now: their ids differ.
    EXPECT_FALSE(same_bits(values(*p, 0), values(*p, 1)));
    // a's noise is perlin's with the derived seed written in.
    const std::string expected_a =
        R"({"texgraph": 1, "nodes": {"a": {"type": "perlin", "frequency": 4, "seed": )" +
        std::to_string(derive_seed(5, "a", 0)) + R"(}}, "outputs": {"a": "a"}})";
    const std::string expected_c =
        R"({"texgraph": 1, "nodes": {"c": {"type": "value", "frequency": 4, "seed": )" +
        std::to_string(derive_seed(5, "c", 9)) + R"(}}, "outputs": {"c": "c"}})";
    EXPECT_TRUE(same_bits(values(*p, 0), values(*test::compile_ok(expected_a))));
    EXPECT_TRUE(same_bits(values(*p, 2), values(*test::compile_ok(expected_c))));
}

TEST(GraphSeed, ReorderingNodesChangesNothing) {
    const std::string reordered = R"({"texgraph": 1, "seed": 5, "nodes": {
    "g": {"type": "gradient"},
    "c": {"type": "value", "frequency": 4, "seed": 9},
    "b": {"type": "perlin", "frequency": 4},
    "a": {"type": "perlin", "frequency": 4}},
  "outputs": {"a": "a", "b": "b", "c": "c", "g": "g"}})";
    const auto p = test::compile_ok(kSeeded);
    const auto q = test::compile_ok(reordered);
    ASSERT_TRUE(p && q);
    for (size_t o = 0; o < 4; ++o) EXPECT_TRUE(same_bits(values(*p, o), values(*q, o))) << o;
}

TEST(GraphSeed, RenamingANodeChangesOnlyThatNode) {
    std::string renamed = replace(kSeeded, "\"b\": {", "\"b2\": {");
    renamed = replace(renamed, "\"b\": \"b\"", "\"b\": \"b2\"");
    const auto p = test::compile_ok(kSeeded);
    const auto q = test::compile_ok(renamed);
    ASSERT_TRUE(p && q);
    EXPECT_TRUE(same_bits(values(*p, 0), values(*q, 0)));
    EXPECT_FALSE(same_bits(values(*p, 1), values(*q, 1)));
    EXPECT_TRUE(same_bits(values(*p, 2), values(*q, 2)));
    EXPECT_TRUE(same_bits(values(*p, 3), values(*q, 3)));
}

TEST(GraphSeed, ChangingTheGraphSeedChangesEverySeededNode) {
    const auto p = test::compile_ok(kSeeded);
    const auto q = compile_ok_with(kSeeded, {{"seed", "6"}});
    const auto r = test::compile_ok(replace(kSeeded, "\"seed\": 5,", "\"seed\": 6,"));
    ASSERT_TRUE(p && q && r);
    for (size_t o = 0; o < 3; ++o) EXPECT_FALSE(same_bits(values(*p, o), values(*q, o))) << o;
    EXPECT_TRUE(same_bits(values(*p, 3), values(*q, 3)));  // the gradient has no seed
    // --set seed=6 is "seed": 6 in the file.
    for (size_t o = 0; o < 4; ++o) EXPECT_TRUE(same_bits(values(*q, o), values(*r, o))) << o;
    // And it turns derivation on for a graph without a seed.
    const std::string unseeded = replace(kSeeded, "\"seed\": 5,", "");
    const auto s = compile_ok_with(unseeded, {{"seed", "5"}});
    for (size_t o = 0; o < 4; ++o) EXPECT_TRUE(same_bits(values(*p, o), values(*s, o))) << o;
}

TEST(GraphSeed, SeedKeyIsValidated) {
    const std::string text = replace(kSeeded, "\"seed\": 5,", "\"seed\": 1.5,");
    EXPECT_EQ(errors(text), "test.json:" + at(text, "1.5") +
                                ": error: \"seed\" must be an integer in [0, 2147483647], got 1.5\n");
}

TEST(GraphSeed, DerivedSeedsAreInTheSeedRangeAndDependOnEveryPart) {
    const uint32_t s = derive_seed(5, "a", 0);
    EXPECT_LE(s, static_cast<uint32_t>(kMaxSeed));
    EXPECT_EQ(s, derive_seed(5, "a", 0));
    EXPECT_NE(s, derive_seed(6, "a", 0));
    EXPECT_NE(s, derive_seed(5, "b", 0));
    EXPECT_NE(s, derive_seed(5, "a", 1));
    for (uint64_t g = 0; g < 1000; ++g)
        EXPECT_LE(derive_seed(g, "node", g * 7), static_cast<uint32_t>(kMaxSeed));
}

}  // namespace
}  // namespace texgraph
