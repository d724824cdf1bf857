// Validation of graph files: one test per rule. Each test compiles an inline graph and
// checks where the diagnostic points (line and column, from an independent search of the
// text), which node and field it names, and its exact message.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_util.hpp"
#include "graph/program.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

using test::contains;

using test::compile_diags;

/// Line and column (1-based, counting bytes, as the parser does) of the start of the
/// `occurrence`-th (0-based) appearance of `needle` in `text`.
SourceLoc loc_of(const std::string& text, const std::string& needle, int occurrence = 0) {
    size_t pos = text.find(needle);
    for (int i = 0; i < occurrence && pos != std::string::npos; ++i) pos = text.find(needle, pos + 1);
    if (pos == std::string::npos) {
        ADD_FAILURE() << "'" << needle << "' (occurrence " << occurrence << ") is not in the test text";
        return {};
    }
    SourceLoc loc{1, 1};
    for (size_t i = 0; i < pos; ++i) {
        if (text[i] == '\n') {
            ++loc.line;
            loc.column = 1;
        } else {
            ++loc.column;
        }
    }
    return loc;
}

std::vector<Diagnostic> of_severity(const Diagnostics& diags, Severity severity) {
    std::vector<Diagnostic> v;
    for (const auto& d : diags.items())
        if (d.severity == severity) v.push_back(d);
    return v;
}
std::vector<Diagnostic> errors_of(const Diagnostics& diags) { return of_severity(diags, Severity::Error); }
std::vector<Diagnostic> warnings_of(const Diagnostics& diags) {
    return of_severity(diags, Severity::Warning);
}

/// What a diagnostic must say. Empty node, node_type or field mean "not about one".
struct Expected {
    SourceLoc loc;
    std::string node;
    std::string node_type;
    std::string field;
    std::string message;
};

::testing::AssertionResult matches(const Diagnostic& d, const Expected& e) {
    auto fail = [&] {
        return ::testing::AssertionFailure()
               << "\n  actual:   " << d.loc.line << ":" << d.loc.column << " node '" << d.node << "' ("
               << d.node_type << ") field '" << d.field << "': " << d.message
               << "\n  expected: " << e.loc.line << ":" << e.loc.column << " node '" << e.node << "' ("
               << e.node_type << ") field '" << e.field << "': " << e.message;
    };
    if (d.loc.line != e.loc.line || d.loc.column != e.loc.column || d.node != e.node ||
        d.node_type != e.node_type || d.field != e.field || d.message != e.message)
        return fail();
    return ::testing::AssertionSuccess();
}

// --- A valid graph ------------------------------------------------------------------------

TEST(GraphValidation, AcceptsValidGraphWithoutDiagnostics) {
    const std::string text = R"({
  "texgraph": 1,
  "name": "marble",
  "nodes": {
    "base":   {"type": "perlin", "frequency": 8, "seed": 7},
    "turb":   {"type": "turbulence", "input": "base", "octaves": 6},
    "veins":  {"type": "sine", "input": "turb", "scale": 4},
    "albedo": {"type": "ramp", "input": "veins",
               "stops": [[0.0, [0.12, 0.10, 0.09]], [1.0, [0.92, 0.90, 0.86]]]}
  },
  "outputs": {"albedo": {"node": "albedo", "color_space": "srgb"},
              "height": "turb"}
})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_TRUE(diags.items().empty()) << diags.format();
    EXPECT_EQ(diags.format(), "");
    const auto program = test::compile_ok(text);
    ASSERT_NE(program, nullptr);
    EXPECT_EQ(program->outputs().size(), 2u);
    EXPECT_TRUE(program->tileable());
}

// --- JSON syntax --------------------------------------------------------------------------

TEST(GraphValidation, ReportsMissingCommaWhereTheNextMemberStarts) {
    const std::string text = R"({
  "texgraph": 1
  "nodes": {}
})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"nodes\""), "", "", "",
                                           "expected ',' or '}' after an object member, got '\"'"}));
    EXPECT_EQ(diags.format(), "test.json:3:3: error: expected ',' or '}' after an object member, got '\"'\n");
}

TEST(GraphValidation, ReportsUnterminatedStringAtItsOpeningQuote) {
    const std::string text = "{\"texgraph\": 1, \"nodes\": {\"a\": {\"type\": \"perl";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"perl"), "", "", "", "unterminated string"}));
}

TEST(GraphValidation, ReportsNewlineInsideAString) {
    const std::string text = "{\"texgraph\": 1, \"name\": \"two\nlines\"}";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\nlines"), "", "", "",
                                           "unterminated string (newline inside a string)"}));
}

TEST(GraphValidation, ReportsTextAfterTheDocument) {
    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"type": "perlin"}}, "outputs": {"o": "a"}}
}
)";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {{2, 1}, "", "", "", "unexpected text after the JSON document"}));
}

TEST(GraphValidation, ReportsTrailingCommaInObject) {
    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"type": "perlin",}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {loc_of(text, "}}"), "", "", "", "expected a string key, got '}'"}));
}

TEST(GraphValidation, ReportsNestingDeeperThan64Levels) {
    // 64 levels are accepted by the reader (the file is then rejected as not an object);
    // the 65th opening bracket is the error.
    const std::string ok = std::string(64, '[') + std::string(64, ']');
    const Diagnostics shallow = compile_diags(ok);
    ASSERT_EQ(shallow.items().size(), 1u) << shallow.format();
    EXPECT_TRUE(matches(shallow.items()[0],
                        {{1, 1}, "", "", "", "a graph file must be a JSON object, got an array"}));

    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"type": "perlin", "frequency": )" +
                             std::string(100, '[') + std::string(100, ']') + "}}}";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    // The root object, "nodes" and node "a" are three levels: the 62nd '[' is the 65th level.
    SourceLoc expected = loc_of(text, "[");
    expected.column += 61;
    EXPECT_TRUE(matches(diags.items()[0], {expected, "", "", "", "nesting deeper than 64 levels"}));
}

TEST(GraphValidation, ReportsDuplicateNodeIdAtTheSecondKey) {
    const std::string text = R"({
  "texgraph": 1,
  "nodes": {
    "a": {"type": "perlin"},
    "a": {"type": "perlin", "seed": 2}
  },
  "outputs": {"o": "a"}
})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"a\"", 1), "", "", "", "duplicate key \"a\""}));
    EXPECT_EQ(diags.format(), "test.json:5:5: error: duplicate key \"a\"\n");
}

TEST(GraphValidation, ReportsInvalidNumbersAtTheNumber) {
    struct Case {
        std::string number;
        std::string message;
        int column_offset;  // from the start of the number
    };
    const std::vector<Case> cases = {
        {"1.", "invalid number: expected digits after '.'", 2},
        {"1e", "invalid number: expected digits in the exponent", 2},
        {"-", "invalid number", 1},
        {"12abc", "invalid number", 2},
        {"1e999", "number out of range: 1e999", 0},
        {"-1e400", "number out of range: -1e400", 0},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.number);
        const std::string text =
            "{\"texgraph\": 1, \"nodes\": {\"a\": {\"type\": \"perlin\", \"frequency\": " + c.number +
            "}}, \"outputs\": {\"o\": \"a\"}}";
        const Diagnostics diags = compile_diags(text);
        ASSERT_EQ(diags.items().size(), 1u) << diags.format();
        SourceLoc expected = loc_of(text, c.number + "}");
        expected.column += c.column_offset;
        EXPECT_TRUE(matches(diags.items()[0], {expected, "", "", "", c.message}));
    }
}

TEST(GraphValidation, ReportsEmptyFile) {
    const Diagnostics diags = compile_diags("");
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {{1, 1}, "", "", "", "expected a value, got the end of the file"}));
    EXPECT_EQ(diags.format(), "test.json:1:1: error: expected a value, got the end of the file\n");
}

// --- The top level ------------------------------------------------------------------------

TEST(GraphValidation, ReportsFileThatIsNotAnObject) {
    const Diagnostics diags = compile_diags(R"(  "marble")");
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {{1, 3}, "", "", "", "a graph file must be a JSON object, got \"marble\""}));
}

TEST(GraphValidation, ReportsMissingVersionAtTheRootObject) {
    const std::string text = R"(
{"nodes": {"a": {"type": "perlin"}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {{2, 1}, "", "", "", "missing \"texgraph\": 1 (the file format version)"}));
}

TEST(GraphValidation, ReportsUnsupportedVersionAtTheValue) {
    for (const std::string version : {"2", "\"1\"", "0.5"}) {
        SCOPED_TRACE(version);
        const std::string text = "{\"texgraph\": " + version +
                                 ", \"nodes\": {\"a\": {\"type\": \"perlin\"}}, \"outputs\": {\"o\": \"a\"}}";
        const Diagnostics diags = compile_diags(text);
        ASSERT_EQ(diags.items().size(), 1u) << diags.format();
        EXPECT_TRUE(
            matches(diags.items()[0],
                    {{1, 14}, "", "", "", "unsupported file format version " + version + " (expected 1)"}));
    }
}

TEST(GraphValidation, ReportsUnknownTopLevelKeyWithSuggestion) {
    const std::string text = R"({
  "texgraph": 1,
  "descripton": "typo",
  "colour": 1,
  "nodes": {"a": {"type": "perlin"}},
  "outputs": {"o": "a"}
})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {loc_of(text, "\"descripton\""), "", "", "",
                                   "unknown top-level key \"descripton\" (did you mean 'description'?)"}));
    EXPECT_TRUE(matches(diags.items()[1],
                        {loc_of(text, "\"colour\""), "", "", "", "unknown top-level key \"colour\""}));
}

TEST(GraphValidation, ReportsWronglyTypedTopLevelValues) {
    const std::string text = R"({"texgraph": 1, "tileable": "yes", "name": 3,
 "nodes": {"a": {"type": "perlin"}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"yes\""), "", "", "",
                                           "\"tileable\" must be true or false, got \"yes\""}));
    EXPECT_TRUE(
        matches(diags.items()[1], {loc_of(text, "3,"), "", "", "", "\"name\" must be a string, got 3"}));
}

TEST(GraphValidation, ReportsNodesThatIsNotAnObject) {
    const std::string text = R"({"texgraph": 1, "nodes": [{"type": "perlin"}], "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    ASSERT_EQ(errors.size(), 2u) << diags.format();
    EXPECT_TRUE(matches(errors[0], {loc_of(text, "[{"), "", "", "",
                                    "\"nodes\" must be an object of node id -> node, got an array"}));
    // With no nodes read, the output's node is unknown too.
    EXPECT_TRUE(
        matches(errors[1], {loc_of(text, "\"a\""), "", "", "", "output 'o' refers to unknown node 'a'"}));
}

TEST(GraphValidation, ReportsMissingNodes) {
    const std::string text = R"({"texgraph": 1, "outputs": {}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {{1, 1}, "", "", "", "missing \"nodes\""}));
}

TEST(GraphValidation, ReportsTooManyNodes) {
    std::string text = R"({"texgraph": 1, "nodes": {)";
    for (int i = 0; i <= 4096; ++i)
        text += (i ? ", \"n" : "\"n") + std::to_string(i) + "\": {\"type\": \"perlin\"}";
    text += R"(}, "outputs": {"o": "n0"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    ASSERT_GE(errors.size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(errors[0], {loc_of(text, "{\"n0\""), "", "", "", "too many nodes: 4097 (at most 4096)"}));
}

// --- Nodes --------------------------------------------------------------------------------

TEST(GraphValidation, ReportsNodeThatIsNotAnObject) {
    const std::string text = R"({"texgraph": 1, "nodes": {"a": "perlin"}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"perlin\""), "a", "", "",
                                           "must be an object with a \"type\", got \"perlin\""}));
    EXPECT_EQ(diags.format(),
              "test.json:1:32: error: node 'a': must be an object with a \"type\", got \"perlin\"\n");
}

TEST(GraphValidation, ReportsNodeWithoutTypeAtTheNodeObject) {
    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"frequency": 4}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "{\"frequency\""), "a", "", "", "has no \"type\""}));
}

TEST(GraphValidation, ReportsTypeThatIsNotAString) {
    const std::string text =
        R"({"texgraph": 1, "nodes": {"a": {"type": ["perlin"]}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "[\"perlin\"]"), "a", "", "",
                                           "\"type\" must be a string, got an array"}));
}

TEST(GraphValidation, ReportsUnknownNodeTypeWithSuggestion) {
    const std::string text = R"({
  "texgraph": 1,
  "nodes": {
    "a": {"type": "perlinn"},
    "b": {"type": "zzzzzz"},
    "c": {"type": "abs", "input": "a"}
  },
  "outputs": {"o": "c", "p": "b"}
})";
    const Diagnostics diags = compile_diags(text);
    // The node connected to the unknown one gets no further error.
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"perlinn\""), "a", "", "",
                                           "unknown node type 'perlinn' (did you mean 'perlin'?)"}));
    EXPECT_TRUE(
        matches(diags.items()[1], {loc_of(text, "\"zzzzzz\""), "b", "", "", "unknown node type 'zzzzzz'"}));
    EXPECT_EQ(diags.format(),
              "test.json:4:19: error: node 'a': unknown node type 'perlinn' (did you mean 'perlin'?)\n"
              "test.json:5:19: error: node 'b': unknown node type 'zzzzzz'\n");
}

TEST(GraphValidation, ReportsInvalidNodeId) {
    const std::string text =
        R"({"texgraph": 1, "nodes": {"my node": {"type": "perlin"}}, "outputs": {"o": "my node"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    ASSERT_EQ(errors.size(), 1u) << diags.format();
    EXPECT_TRUE(matches(errors[0], {loc_of(text, "\"my node\""), "", "", "",
                                    "invalid node id \"my node\": use letters, digits, '_', '-' and '.'"}));
}

// --- Fields -------------------------------------------------------------------------------

TEST(GraphValidation, ReportsUnknownFieldAtItsKeyWithSuggestion) {
    const std::string text = R"({
  "texgraph": 1,
  "nodes": {
    "base": {"type": "perlin", "frequncy": 8, "colour": 1}
  },
  "outputs": {"height": "base"}
})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"frequncy\""), "base", "perlin", "frequncy",
                                           "is not a field of 'perlin' (did you mean 'frequency'?)"}));
    EXPECT_TRUE(matches(diags.items()[1], {loc_of(text, "\"colour\""), "base", "perlin", "colour",
                                           "is not a field of 'perlin'"}));
    EXPECT_EQ(
        diags.format(),
        "test.json:4:32: error: node 'base' (perlin): field 'frequncy' is not a field of 'perlin' (did you "
        "mean 'frequency'?)\n"
        "test.json:4:47: error: node 'base' (perlin): field 'colour' is not a field of 'perlin'\n");
}

TEST(GraphValidation, ReportsStringForNumberParameter) {
    const std::string text =
        R"({"texgraph": 1, "nodes": {"a": {"type": "perlin", "seed": "base"}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0],
                {loc_of(text, "\"base\""), "a", "perlin", "seed",
                 "must be an integer in [0, 2147483647], got \"base\" (an integer field takes no node id; to "
                 "set it from outside the file, declare a graph parameter and write \"$name\")"}));
}

TEST(GraphValidation, AnInlineNodeObjectAsAnInputSaysHowToConnect) {
    const std::string text =
        R"({"texgraph": 1, "nodes": {"a": {"type": "abs", "input": {"type": "perlin"}}}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "{\"type\": \"perlin\"}"), "a", "abs", "input",
                         "must be a number, [r, g, b] or the id of a node, got an object (inputs name nodes: "
                         "declare the node under \"nodes\" with an id and write that id here, e.g. "
                         "\"input\": \"base\")"}));
}

TEST(GraphValidation, ReportsColourConstantForFloatInput) {
    const std::string text =
        R"({"texgraph": 1, "nodes": {"m": {"type": "mix", "factor": [1, 0, 0]}}, "outputs": {"o": "m"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {loc_of(text, "[1, 0, 0]"), "m", "mix", "factor",
                                   "expects a float (a number or a node id), got a colour [r, g, b]"}));
}

TEST(GraphValidation, ReportsWrongShapeForInput) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "m": {"type": "mix", "a": [1, 0], "factor": true}
}, "outputs": {"o": "m"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "[1, 0]"), "m", "mix", "a",
                                           "must be a number, [r, g, b] or the id of a node, got an array"}));
    EXPECT_TRUE(matches(diags.items()[1], {loc_of(text, "true"), "m", "mix", "factor",
                                           "must be a number or the id of a node, got true"}));
}

TEST(GraphValidation, ReportsConstantOutsideTheFloatRange) {
    // JSON allows 1e300, but it would become infinity as a float constant.
    const std::string text = R"({"texgraph": 1, "nodes": {
  "a": {"type": "constant", "value": 1e300},
  "b": {"type": "constant", "value": [0, -1e39, 0]}
}, "outputs": {"a": "a", "b": "b"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "1e300"), "a", "constant", "value",
                         "must be within the float range (magnitude at most 3.4e+38), got 1e+300"}));
    EXPECT_TRUE(matches(diags.items()[1],
                        {loc_of(text, "-1e39"), "b", "constant", "value",
                         "must be within the float range (magnitude at most 3.4e+38), got -1e+39"}));
}

TEST(GraphValidation, ReportsNumberForEnumAndSuggestsChoice) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "position", "axis": 0},
  "q": {"type": "position", "axis": "xy"}
}, "outputs": {"p": "p", "q": "q"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    ASSERT_EQ(errors.size(), 2u) << diags.format();
    EXPECT_TRUE(matches(errors[0], {loc_of(text, "0}"), "p", "position", "axis",
                                    "must be one of \"xyz\", \"x\", \"y\", \"z\", got 0"}));
    EXPECT_TRUE(matches(errors[1],
                        {loc_of(text, "\"xy\""), "q", "position", "axis",
                         "must be one of \"xyz\", \"x\", \"y\", \"z\", got \"xy\" (did you mean 'xyz'?)"}));
}

TEST(GraphValidation, ReportsNonBoolForBoolField) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "f": {"type": "fbm", "input": "p", "normalize": 1}
}, "outputs": {"o": "f"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "1}"), "f", "fbm", "normalize", "must be true or false, got 1"}));
}

TEST(GraphValidation, ReportsFractionForIntegerField) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "t": {"type": "turbulence", "input": "p", "octaves": 2.5}
}, "outputs": {"o": "t"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "2.5"), "t", "turbulence", "octaves",
                                           "must be an integer in [1, 16], got 2.5"}));
}

TEST(GraphValidation, ReportsOutOfRangeIntegerAtTheValue) {
    const std::string text = R"({
  "texgraph": 1,
  "nodes": {
    "base": {"type": "perlin"},
    "turb": {"type": "turbulence", "input": "base", "octaves": 40}
  },
  "outputs": {"height": "turb"}
})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "40"), "turb", "turbulence", "octaves",
                                           "must be an integer in [1, 16], got 40"}));
    EXPECT_EQ(diags.format(),
              "test.json:5:64: error: node 'turb' (turbulence): field 'octaves' must be an integer in [1, "
              "16], got 40\n");
    EXPECT_EQ(diags.error_count(), 1u);
}

TEST(GraphValidation, ReportsOutOfRangeNumber) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "f": {"type": "fbm", "input": "p", "gain": -0.25}
}, "outputs": {"o": "f"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "-0.25"), "f", "fbm", "gain",
                                           "must be a number in [0, 1], got -0.25"}));
}

TEST(GraphValidation, ReportsBadVectorComponentWhereItStands) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "a": {"type": "perlin", "frequency": [4, "x", 4]},
  "b": {"type": "perlin", "frequency": [4, 4, 9999]},
  "c": {"type": "perlin", "frequency": [4, 4]},
  "d": {"type": "perlin", "offset": 1e7}
}, "outputs": {"a": "a", "b": "b", "c": "c", "d": "d"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 4u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"x\""), "a", "perlin", "frequency",
                                           "component y must be a number in [-4096, 4096], got \"x\""}));
    EXPECT_TRUE(matches(diags.items()[1], {loc_of(text, "9999"), "b", "perlin", "frequency",
                                           "component z must be a number in [-4096, 4096], got 9999"}));
    EXPECT_TRUE(matches(diags.items()[2],
                        {loc_of(text, "[4, 4]"), "c", "perlin", "frequency",
                         "must be a number or [x, y, z] in [-4096, 4096], got an array of 2 elements"}));
    EXPECT_TRUE(matches(diags.items()[3], {loc_of(text, "1e7"), "d", "perlin", "offset",
                                           "must have components in [-1000000, 1000000], got 10000000"}));
}

TEST(GraphValidation, ReportsBadRampStops) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "a": {"type": "ramp", "input": "p", "stops": []},
  "b": {"type": "ramp", "input": "p", "stops": {"0": 1}},
  "c": {"type": "ramp", "input": "p", "stops": [[0, 0], [1, [1, 1]]]},
  "d": {"type": "ramp", "input": "p", "stops": [[0, 0], [1.5, 1]]},
  "e": {"type": "ramp", "input": "p", "stops": [[0, 0], 1]},
  "f": {"type": "ramp", "input": "p", "stops": [[2, 0], [0.5, [1, "x", 1]], [0, 1, 2]]}
}, "outputs": {"a": "a", "b": "b", "c": "c", "d": "d", "e": "e", "f": "f"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 8u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "[]"), "a", "ramp", "stops",
                         "must be a non-empty array of [position, value or [r, g, b]], got an empty array"}));
    EXPECT_TRUE(matches(diags.items()[1],
                        {loc_of(text, "{\"0\""), "b", "ramp", "stops",
                         "must be a non-empty array of [position, value or [r, g, b]], got an object"}));
    // Each bad stop by its number, at the part that is wrong.
    EXPECT_TRUE(
        matches(diags.items()[2], {loc_of(text, "[1, 1]]]"), "c", "ramp", "stops",
                                   "stop 2 of 2 has a value that is neither a number nor [r, g, b]: got "
                                   "an array of 2 elements"}));
    EXPECT_TRUE(matches(diags.items()[3], {loc_of(text, "1.5"), "d", "ramp", "stops",
                                           "stop 2 of 2 has its position outside [0, 1]: got 1.5"}));
    EXPECT_TRUE(matches(diags.items()[4], {loc_of(text, "1]},"), "e", "ramp", "stops",
                                           "stop 2 of 2 must be [position, value or [r, g, b]], got 1"}));
    // Every bad stop of one ramp, not only the first.
    EXPECT_TRUE(matches(diags.items()[5], {loc_of(text, "2, 0]"), "f", "ramp", "stops",
                                           "stop 1 of 3 has its position outside [0, 1]: got 2"}));
    EXPECT_TRUE(
        matches(diags.items()[6], {loc_of(text, "[1, \"x\", 1]"), "f", "ramp", "stops",
                                   "stop 2 of 3 has a value that is neither a number nor [r, g, b]: got "
                                   "an array of 3 elements, not all numbers"}));
    EXPECT_TRUE(
        matches(diags.items()[7], {loc_of(text, "[0, 1, 2]"), "f", "ramp", "stops",
                                   "stop 3 of 3 must be [position, value or [r, g, b]], got an array of 3 "
                                   "elements"}));
}

// A graph with errors still gets every other problem that can be determined: a type mismatch
// downstream of a node whose own field is bad, and the unused-node warning.
TEST(GraphValidation, ErrorsDoNotHideTypeMismatchesOrUnusedNodes) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "c": {"type": "ramp", "input": "p", "stops": [[0, 0], [2, 1]]},
  "p": {"type": "perlin"},
  "f": {"type": "fbm", "input": "p", "octaves": 3},
  "s": {"type": "ramp", "input": "c"},
  "idle": {"type": "perlin"}
}, "outputs": {"o": "s", "g": "f"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    const auto warnings = warnings_of(diags);
    ASSERT_EQ(errors.size(), 2u) << diags.format();
    EXPECT_TRUE(matches(errors[0], {loc_of(text, "2, 1]"), "c", "ramp", "stops",
                                    "stop 2 of 2 has its position outside [0, 1]: got 2"}));
    EXPECT_TRUE(matches(errors[1], {loc_of(text, "\"c\"}"), "s", "ramp", "input",
                                    "expects a float, but node 'c' (ramp) gives a color; convert it with a "
                                    "'luminance' node"}));
    ASSERT_EQ(warnings.size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(warnings[0], {loc_of(text, "\"idle\""), "idle", "perlin", "", "is not used by any output"}));
}

// Only what an output uses can keep the texture from tiling.
TEST(GraphValidation, AnUnusedNodeThatDoesNotTileGetsNoTilingWarning) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "pos": {"type": "position"},
  "n": {"type": "perlin"}
}, "outputs": {"o": "n"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "\"pos\""), "pos", "position", "", "is not used by any output"}));
    const std::string used =
        R"({"texgraph": 1, "nodes": {"pos": {"type": "position"}}, "outputs": {"o": "pos"}})";
    const Diagnostics d2 = compile_diags(used);
    ASSERT_EQ(d2.items().size(), 1u) << d2.format();
    EXPECT_TRUE(contains(d2.items()[0].message, "does not tile")) << d2.format();
}

TEST(GraphValidation, ReportsMissingRequiredInputAtTheNodeObject) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "a": {"type": "abs"}
}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "{\"type\""), "a", "abs", "input",
                                           "is required (connect a node or give a constant)"}));
}

// --- Connections --------------------------------------------------------------------------

TEST(GraphValidation, ReportsDanglingConnectionWithSuggestion) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "perlin1": {"type": "perlin"},
  "t": {"type": "turbulence", "input": "perlin2"}
}, "outputs": {"o": "t", "p": "perlin1"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "\"perlin2\""), "t", "turbulence", "input",
                                           "refers to unknown node 'perlin2' (did you mean 'perlin1'?)"}));
}

TEST(GraphValidation, ReportsDanglingConnectionWithoutInventingOtherErrors) {
    // The unknown id must not be taken for another node (here a colour one, which would
    // add a type mismatch), nor hide an output that names the same unknown id.
    const std::string text = R"({"texgraph": 1, "nodes": {
  "c": {"type": "constant", "value": [1, 0, 0]},
  "r": {"type": "ramp", "input": "q"}
}, "outputs": {"r": "r", "c": "c", "q": "q"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 2u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "\"q\""), "r", "ramp", "input", "refers to unknown node 'q'"}));
    EXPECT_TRUE(matches(diags.items()[1],
                        {loc_of(text, "\"q\"", 2), "", "", "", "output 'q' refers to unknown node 'q'"}));
}

TEST(GraphValidation, ReportsTwoNodeCycleWithItsPath) {
    const std::string text = R"({
  "texgraph": 1,
  "nodes": {
    "a": {"type": "abs", "input": "b"},
    "b": {"type": "abs", "input": "a"}
  },
  "outputs": {"o": "a"}
})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "\"a\"}"), "b", "abs", "input", "makes a cycle: a -> b -> a"}));
    EXPECT_EQ(diags.format(),
              "test.json:5:35: error: node 'b' (abs): field 'input' makes a cycle: a -> b -> a\n");
}

TEST(GraphValidation, ReportsSelfLoop) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "a": {"type": "add", "a": 1, "b": "a"}
}, "outputs": {"o": "a"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {loc_of(text, "\"a\"}"), "a", "add", "b", "makes a cycle: a -> a"}));
}

TEST(GraphValidation, ReportsLongerCycleOnce) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "a": {"type": "add", "a": "p", "b": "c"},
  "b": {"type": "abs", "input": "a"},
  "c": {"type": "abs", "input": "b"}
}, "outputs": {"o": "c"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "\"a\"}"), "b", "abs", "input", "makes a cycle: a -> c -> b -> a"}));
}

TEST(GraphValidation, ReportsColourNodeIntoFloatOnlyInput) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "tint": {"type": "constant", "value": [0.8, 0.2, 0.1]},
  "map":  {"type": "ramp", "input": "tint"}
}, "outputs": {"o": "map"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(
        diags.items()[0],
        {loc_of(text, "\"tint\"}"), "map", "ramp", "input",
         "expects a float, but node 'tint' (constant) gives a color; convert it with a 'luminance' node"}));
}

TEST(GraphValidation, AcceptsColourNodeThroughLuminance) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "tint": {"type": "constant", "value": [0.8, 0.2, 0.1]},
  "lum":  {"type": "luminance", "input": "tint"},
  "map":  {"type": "ramp", "input": "lum"}
}, "outputs": {"o": "map"}})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_EQ(diags.error_count(), 0u) << diags.format();
}

// --- Outputs ------------------------------------------------------------------------------

TEST(GraphValidation, ReportsMissingOutputs) {
    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"type": "perlin"}}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {{1, 1}, "", "", "", "missing \"outputs\" (which nodes to bake)"}));
}

TEST(GraphValidation, ReportsEmptyOrNonObjectOutputs) {
    for (const std::string outputs : {"{}", "\"a\"", "[\"a\"]"}) {
        SCOPED_TRACE(outputs);
        const std::string text =
            R"({"texgraph": 1, "nodes": {"a": {"type": "perlin"}}, "outputs": )" + outputs + "}";
        const Diagnostics diags = compile_diags(text);
        ASSERT_EQ(diags.items().size(), 1u) << diags.format();
        const std::string got = outputs == "{}"      ? "an empty object"
                                : outputs == "\"a\"" ? "\"a\""
                                                     : "an array";
        EXPECT_TRUE(matches(diags.items()[0],
                            {loc_of(text, outputs + "}"), "", "", "",
                             "\"outputs\" must be a non-empty object of output name -> node, got " + got}));
    }
}

TEST(GraphValidation, ReportsOutputReferringToUnknownNode) {
    const std::string text = R"({"texgraph": 1, "nodes": {"albedo": {"type": "perlin"}},
 "outputs": {"o": "albedoo"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    ASSERT_EQ(errors.size(), 1u) << diags.format();
    EXPECT_TRUE(matches(errors[0], {loc_of(text, "\"albedoo\""), "", "", "",
                                    "output 'o' refers to unknown node 'albedoo' (did you mean 'albedo'?)"}));
}

TEST(GraphValidation, ReportsMalformedOutputEntries) {
    const std::string text = R"({"texgraph": 1, "nodes": {"a": {"type": "perlin"}}, "outputs": {
  "cs":   {"node": "a", "color_space": "rgb"},
  "key":  {"node": "a", "nod": "a"},
  "none": {"color_space": "srgb"},
  "num":  3,
  "nid":  {"node": 4},
  "bad name": "a"
}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 6u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0],
                        {loc_of(text, "\"rgb\""), "", "", "",
                         "output 'cs': \"color_space\" must be \"srgb\" or \"linear\", got \"rgb\""}));
    EXPECT_TRUE(matches(diags.items()[1], {loc_of(text, "\"nod\""), "", "", "",
                                           "output 'key': unknown key \"nod\" (did you mean 'node'?)"}));
    EXPECT_TRUE(matches(diags.items()[2], {loc_of(text, "{\"color_space\": \"srgb\"}"), "", "", "",
                                           "output 'none' has no \"node\""}));
    EXPECT_TRUE(matches(diags.items()[3],
                        {loc_of(text, "3,"), "", "", "",
                         "output 'num' must be a node id or {\"node\": id, \"color_space\": ...}, got 3"}));
    EXPECT_TRUE(matches(diags.items()[4],
                        {loc_of(text, "4}"), "", "", "", "output 'nid': \"node\" must be a node id, got 4"}));
    EXPECT_TRUE(matches(diags.items()[5],
                        {loc_of(text, "\"bad name\""), "", "", "",
                         "invalid output name \"bad name\": use letters, digits, '_', '-' and '.'"}));
}

// --- Checks of single node types ----------------------------------------------------------

TEST(GraphValidation, ReportsClampMinAboveMaxAtMax) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "c": {"type": "clamp", "input": "p", "min": 0.75, "max": 0.25}
}, "outputs": {"o": "c"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {loc_of(text, "0.25"), "c", "clamp", "max", "must be at least 'min'"}));
}

TEST(GraphValidation, ReportsTransformWithZeroScale) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "t": {"type": "transform", "input": "p", "scale": [1, 0, 1]}
}, "outputs": {"o": "t"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(matches(diags.items()[0], {loc_of(text, "[1, 0, 1]"), "t", "transform", "scale",
                                           "must not have a component within 1e-6 of zero"}));
}

// --- Tiling -------------------------------------------------------------------------------

TEST(GraphValidation, WarnsWhenTileableFrequencyIsRounded) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin", "frequency": 4.5}
}, "outputs": {"o": "p"}})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_EQ(diags.error_count(), 0u) << diags.format();
    const auto warnings = warnings_of(diags);
    ASSERT_EQ(warnings.size(), 1u) << diags.format();
    EXPECT_TRUE(matches(warnings[0],
                        {loc_of(text, "4.5"), "p", "perlin", "frequency",
                         "is rounded to 5 so that the texture tiles (set \"tileable\": false to keep it)"}));
    EXPECT_EQ(
        diags.format(),
        "test.json:2:40: warning: node 'p' (perlin): field 'frequency' is rounded to 5 so that the texture "
        "tiles (set \"tileable\": false to keep it)\n");
    EXPECT_NE(test::compile_ok(text), nullptr);
}

TEST(GraphValidation, AcceptsFractionalFrequencyWhenNotTileable) {
    const std::string text = R"({"texgraph": 1, "tileable": false, "nodes": {
  "p": {"type": "perlin", "frequency": 4.5}
}, "outputs": {"o": "p"}})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_TRUE(diags.items().empty()) << diags.format();
}

TEST(GraphValidation, ReportsFrequencyAboveLatticePeriodInTileableGraph) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin", "frequency": [4, 300, 4]}
}, "outputs": {"o": "p"}})";
    const Diagnostics diags = compile_diags(text);
    ASSERT_EQ(diags.items().size(), 1u) << diags.format();
    EXPECT_TRUE(
        matches(diags.items()[0], {loc_of(text, "[4, 300, 4]"), "p", "perlin", "frequency",
                                   "must be in [-256, 256] in a tileable graph (the lattice repeats every "
                                   "256 cells), got 300"}));
}

TEST(GraphValidation, AcceptsHighFrequencyWhenNotTileable) {
    const std::string text = R"({"texgraph": 1, "tileable": false, "nodes": {
  "p": {"type": "perlin", "frequency": 300}
}, "outputs": {"o": "p"}})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_TRUE(diags.items().empty()) << diags.format();
    const auto program = test::compile_ok(text);
    ASSERT_NE(program, nullptr);
    EXPECT_FALSE(program->tileable());
}

TEST(GraphValidation, WarnsWhenLacunarityIsRounded) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "p": {"type": "perlin"},
  "f": {"type": "fbm", "input": "p", "lacunarity": 2.5}
}, "outputs": {"o": "f"}})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_EQ(diags.error_count(), 0u) << diags.format();
    const auto warnings = warnings_of(diags);
    ASSERT_EQ(warnings.size(), 1u) << diags.format();
    EXPECT_TRUE(matches(warnings[0],
                        {loc_of(text, "2.5"), "f", "fbm", "lacunarity",
                         "is rounded to 3 so that every octave tiles (set \"tileable\": false to keep it)"}));
}

// --- Unused nodes -------------------------------------------------------------------------

TEST(GraphValidation, WarnsAboutUnusedNodeAtItsKey) {
    const std::string text = R"({"texgraph": 1, "nodes": {
  "used":   {"type": "perlin"},
  "unused": {"type": "perlin", "seed": 3}
}, "outputs": {"o": "used"}})";
    const Diagnostics diags = compile_diags(text);
    EXPECT_EQ(diags.error_count(), 0u) << diags.format();
    const auto warnings = warnings_of(diags);
    ASSERT_EQ(warnings.size(), 1u) << diags.format();
    EXPECT_TRUE(matches(warnings[0],
                        {loc_of(text, "\"unused\""), "unused", "perlin", "", "is not used by any output"}));
    EXPECT_EQ(diags.format(), "test.json:3:3: warning: node 'unused' (perlin): is not used by any output\n");
    EXPECT_NE(test::compile_ok(text), nullptr);
}

// --- Every problem, not just the first ----------------------------------------------------

TEST(GraphValidation, ReportsEveryIndependentError) {
    const std::string text = R"({
  "texgraph": 1,
  "nodes": {
    "base":  {"type": "perlin", "frequency": 8, "sed": 7},
    "turb":  {"type": "turbulence", "input": "base", "octaves": 40},
    "odd":   {"type": "voronoi"},
    "loose": {"type": "abs", "input": "nowhere"},
    "a":     {"type": "abs", "input": "b"},
    "b":     {"type": "abs", "input": "a"},
    "tint":  {"type": "constant", "value": [1, 0, 0]},
    "map":   {"type": "ramp", "input": "tint"},
    "lim":   {"type": "clamp", "input": 0.5, "min": 1, "max": 0}
  },
  "outputs": {"height": "turb", "loop": "a", "map": "map", "lim": "lim",
              "odd": {"node": "odd", "color_space": "sRGB"}}
})";
    const Diagnostics diags = compile_diags(text);
    const std::string all = diags.format();
    EXPECT_EQ(diags.error_count(), 8u) << all;
    EXPECT_TRUE(
        contains(all,
                 "test.json:4:49: error: node 'base' (perlin): field 'sed' is not a field of 'perlin' "
                 "(did you mean 'seed'?)\n"))
        << all;
    EXPECT_TRUE(
        contains(all,
                 "test.json:5:65: error: node 'turb' (turbulence): field 'octaves' must be an integer "
                 "in [1, 16], got 40\n"))
        << all;
    EXPECT_TRUE(contains(all, "test.json:6:23: error: node 'odd': unknown node type 'voronoi'\n")) << all;
    EXPECT_TRUE(contains(all,
                         "test.json:7:39: error: node 'loose' (abs): field 'input' refers to unknown node "
                         "'nowhere'\n"))
        << all;
    EXPECT_TRUE(
        contains(all, "test.json:9:39: error: node 'b' (abs): field 'input' makes a cycle: a -> b -> a\n"))
        << all;
    EXPECT_TRUE(contains(all,
                         "test.json:11:40: error: node 'map' (ramp): field 'input' expects a float, but node "
                         "'tint' (constant) gives a color; convert it with a 'luminance' node\n"))
        << all;
    EXPECT_TRUE(
        contains(all, "test.json:12:63: error: node 'lim' (clamp): field 'max' must be at least 'min'\n"))
        << all;
    EXPECT_TRUE(
        contains(all,
                 "test.json:15:53: error: output 'odd': \"color_space\" must be \"srgb\" or \"linear\", "
                 "got \"sRGB\"\n"))
        << all;
}

TEST(GraphValidation, ReportsErrorsInEveryNodeOfTheSameKind) {
    // Ten independent range errors give ten diagnostics, in file order.
    std::string text = R"({"texgraph": 1, "nodes": {"p": {"type": "perlin"})";
    for (int i = 0; i < 10; ++i)
        text += ",\n\"t" + std::to_string(i) +
                "\": {\"type\": \"turbulence\", \"input\": \"p\", \"octaves\": " + std::to_string(20 + i) +
                "}";
    text += R"(}, "outputs": {"o": "p"}})";
    const Diagnostics diags = compile_diags(text);
    const auto errors = errors_of(diags);
    ASSERT_EQ(errors.size(), 10u) << diags.format();
    for (int i = 0; i < 10; ++i) {
        const std::string value = std::to_string(20 + i);
        EXPECT_TRUE(matches(errors[i], {{i + 2, 55},
                                        "t" + std::to_string(i),
                                        "turbulence",
                                        "octaves",
                                        "must be an integer in [1, 16], got " + value}));
    }
}

TEST(GraphValidation, BoundsTheLongestChainOfConnections) {
    // A chain of 300 abs nodes, listed consumer first: the 257th node of the chain is the
    // first one too deep, whatever the order of the file.
    std::string nodes = R"("n0": {"type": "perlin"})";
    for (int i = 1; i < 300; ++i)
        nodes = "\"n" + std::to_string(i) + "\": {\"type\": \"abs\", \"input\": \"n" + std::to_string(i - 1) +
                "\"},\n" + nodes;
    const std::string text =
        "{\"texgraph\": 1, \"nodes\": {" + nodes + "}, \"outputs\": {\"out\": \"n299\"}}";
    const Diagnostics d = compile_diags(text);
    const auto errors = errors_of(d);
    ASSERT_EQ(errors.size(), 1u) << d.format();
    EXPECT_TRUE(matches(errors[0], {loc_of(text, "\"n256\": {"), "n256", "abs", "",
                                    "ends a chain of more than 256 connected nodes"}));
    // 256 nodes are fine.
    std::string ok = R"("n0": {"type": "perlin"})";
    for (int i = 1; i < 256; ++i)
        ok += ",\n\"n" + std::to_string(i) + "\": {\"type\": \"abs\", \"input\": \"n" +
              std::to_string(i - 1) + "\"}";
    EXPECT_FALSE(compile_diags("{\"texgraph\": 1, \"nodes\": {" + ok + "}, \"outputs\": {\"out\": \"n255\"}}")
                     .has_errors());
}

TEST(GraphValidation, BoundsEvaluationsPerPoint) {
    // Three nested 16-octave fractals evaluate the noise 16^3 = 4096 times per point.
    const std::string text = R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin"},
        "a": {"type": "fbm", "input": "n", "octaves": 16, "lacunarity": 1},
        "b": {"type": "fbm", "input": "a", "octaves": 16, "lacunarity": 1},
        "c": {"type": "fbm", "input": "b", "octaves": 16, "lacunarity": 1}},
        "outputs": {"out": "c"}})";
    const Diagnostics d = compile_diags(text);
    const auto errors = errors_of(d);
    ASSERT_EQ(errors.size(), 1u) << d.format();
    EXPECT_TRUE(
        matches(errors[0], {loc_of(text, "\"n\": {"), "n", "perlin", "",
                            "is evaluated 4096 times per point, and the graph 4369 times (at most 4096): "
                            "nested fractals multiply their octaves"}));
    // Two levels are fine.
    const std::string two = R"({"texgraph": 1, "nodes": {
        "n": {"type": "perlin"},
        "a": {"type": "fbm", "input": "n", "octaves": 16},
        "b": {"type": "fbm", "input": "a", "octaves": 16}},
        "outputs": {"out": "b"}})";
    EXPECT_FALSE(compile_diags(two).has_errors()) << compile_diags(two).format();
}

TEST(GraphValidation, BoundsTheMemoryOfNoiseTables) {
    std::string nodes = R"("n0": {"type": "perlin", "seed": 0})";
    std::string sum = "n0";
    for (int i = 1; i < 40; ++i) {
        nodes +=
            ",\n\"n" + std::to_string(i) + "\": {\"type\": \"perlin\", \"seed\": " + std::to_string(i) + "}";
        nodes += ",\n\"s" + std::to_string(i) + "\": {\"type\": \"add\", \"a\": \"" + sum + "\", \"b\": \"n" +
                 std::to_string(i) + "\"}";
        sum = "s" + std::to_string(i);
    }
    const std::string text = "{\"texgraph\": 1, \"tileable\": false, \"nodes\": {" + nodes +
                             "}, \"outputs\": {\"out\": \"" + sum + "\"}}";
    Diagnostics d("test.json");
    CompileOptions small;
    small.max_memory = size_t{8} << 20;  // 8 MiB: about ten lattices of period 256
    EXPECT_EQ(compile_text(text, "test.json", builtin_nodes(), d, small), nullptr);
    ASSERT_EQ(errors_of(d).size(), 1u) << d.format();
    EXPECT_NE(errors_of(d)[0].message.find("brings the graph's tables to more than 8 MiB"), std::string::npos)
        << d.format();
    EXPECT_FALSE(compile_diags(text).has_errors());  // the default budget holds 40 of them
}

TEST(GraphValidation, BoundsTheNumberOfRampStops) {
    std::string stops;
    for (int i = 0; i < 300; ++i) stops += (i ? ", " : "") + std::string("[0.5, 1]");
    const std::string text = R"({"texgraph": 1, "nodes": {"n": {"type": "perlin"},
        "r": {"type": "ramp", "input": "n", "stops": [)" +
                             stops + R"(]}}, "outputs": {"out": "r"}})";
    const Diagnostics d = compile_diags(text);
    ASSERT_EQ(errors_of(d).size(), 1u) << d.format();
    EXPECT_TRUE(matches(errors_of(d)[0], {loc_of(text, "[[0.5"), "r", "ramp", "stops",
                                          "may have at most 256 stops, got 300"}));
}

}  // namespace
}  // namespace texgraph
