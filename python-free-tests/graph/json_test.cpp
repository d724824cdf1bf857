// The located JSON reader: values, locations, and syntax errors with line and column.

#include "graph/json.hpp"

#include <gtest/gtest.h>

namespace texgraph {
namespace {

JsonValue parse_ok(const std::string& text) {
    JsonError err;
    auto v = parse_json(text, err);
    EXPECT_TRUE(v.has_value()) << err.loc.line << ":" << err.loc.column << " " << err.message;
    return v ? *v : JsonValue{};
}

JsonError parse_fail(const std::string& text, int max_depth = 64) {
    JsonError err;
    EXPECT_FALSE(parse_json(text, err, max_depth).has_value()) << text;
    return err;
}

TEST(Json, ParsesValuesWithTheirLocations) {
    const JsonValue v = parse_ok(
        "{\n  \"a\": [1, 2.5, -3e2],\n  \"b\": {\"c\": \"x\\u00e9\\n\"},\n  \"d\": true, \"e\": null\n}");
    ASSERT_TRUE(v.is_object());
    ASSERT_EQ(v.members.size(), 4u);
    const auto* a = v.find("a");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->key_loc.line, 2);
    EXPECT_EQ(a->key_loc.column, 3);
    EXPECT_EQ(a->value.loc.line, 2);
    EXPECT_EQ(a->value.loc.column, 8);
    ASSERT_EQ(a->value.items.size(), 3u);
    EXPECT_TRUE(a->value.items[0].integral);
    EXPECT_FALSE(a->value.items[1].integral);
    EXPECT_DOUBLE_EQ(a->value.items[2].number, -300.0);
    EXPECT_EQ(a->value.items[2].loc.column, 17);
    EXPECT_EQ(v.find("b")->value.find("c")->value.string, "x\xc3\xa9\n");
    EXPECT_TRUE(v.find("d")->value.boolean);
    EXPECT_TRUE(v.find("e")->value.is_null());
    EXPECT_EQ(v.find("e")->value.loc.line, 4);
}

TEST(Json, KeepsMemberOrder) {
    const JsonValue v = parse_ok(R"({"z": 1, "a": 2, "m": 3})");
    ASSERT_EQ(v.members.size(), 3u);
    EXPECT_EQ(v.members[0].key, "z");
    EXPECT_EQ(v.members[1].key, "a");
    EXPECT_EQ(v.members[2].key, "m");
}

TEST(Json, SkipsAUtf8ByteOrderMark) {
    JsonError err;
    const auto v = parse_json("\xEF\xBB\xBF{\"a\": 1}", err);
    ASSERT_TRUE(v) << err.message;
    EXPECT_EQ(v->find("a")->value.loc.column, 7);
    EXPECT_EQ(parse_fail("\xEF\xBB\xBF{\"a\" 1}").loc.column, 6);
}

TEST(Json, DecodesSurrogatePairs) { EXPECT_EQ(parse_ok(R"("\ud83d\ude00")").string, "\xf0\x9f\x98\x80"); }

TEST(Json, ReportsMissingCommaAtTheNextToken) {
    const JsonError e = parse_fail("{\n  \"a\": 1\n  \"b\": 2\n}");
    EXPECT_EQ(e.loc.line, 3);
    EXPECT_EQ(e.loc.column, 3);
    EXPECT_EQ(e.message, "expected ',' or '}' after an object member, got '\"'");
}

TEST(Json, ReportsUnterminatedStringAtItsStart) {
    const JsonError e = parse_fail("{\"a\": \"abc");
    EXPECT_EQ(e.loc.line, 1);
    EXPECT_EQ(e.loc.column, 7);
    EXPECT_EQ(e.message, "unterminated string");
}

TEST(Json, ReportsTrailingText) {
    const JsonError e = parse_fail("{} x");
    EXPECT_EQ(e.loc.column, 4);
    EXPECT_EQ(e.message, "unexpected text after the JSON document");
}

TEST(Json, ReportsDuplicateKeys) {
    const JsonError e = parse_fail("{\"a\": 1, \"a\": 2}");
    EXPECT_EQ(e.loc.column, 10);
    EXPECT_EQ(e.message, "duplicate key \"a\"");
}

TEST(Json, BoundsNestingDepth) {
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    const JsonError e = parse_fail(deep);
    EXPECT_EQ(e.message, "nesting deeper than 64 levels");
    EXPECT_EQ(e.loc.column, 65);
}

TEST(Json, RejectsInvalidNumbers) {
    EXPECT_EQ(parse_fail("[01]").message, "invalid number: leading zeros are not allowed");
    EXPECT_EQ(parse_fail("[01]").loc.column, 2);
    EXPECT_EQ(parse_fail("[1.]").message, "invalid number: expected digits after '.'");
    EXPECT_EQ(parse_fail("[1e999]").message, "number out of range: 1e999");
    EXPECT_EQ(parse_ok("[1e-400]").items[0].number, 0.0);  // underflow reads as zero
    EXPECT_EQ(parse_fail("[nan]").message, "expected a value, got 'n'");
    EXPECT_EQ(parse_fail("[12abc]").message, "invalid number");
}

TEST(Json, RejectsEmptyInputAndBadLiterals) {
    EXPECT_EQ(parse_fail("").message, "expected a value, got the end of the file");
    EXPECT_EQ(parse_fail("  \n ").loc.line, 2);
    EXPECT_EQ(parse_fail("[tru]").message, "expected a value, got 't'");
    EXPECT_EQ(parse_fail("{\"a\" 1}").message, "expected ':' after a key, got '1'");
    EXPECT_EQ(parse_fail("{1: 2}").message, "expected a string key, got '1'");
}

TEST(Json, RejectsControlCharactersAndBadEscapes) {
    EXPECT_EQ(parse_fail("\"a\nb\"").message, "unterminated string (newline inside a string)");
    EXPECT_EQ(parse_fail(R"("\q")").message, "invalid escape '\\q'");
    EXPECT_EQ(parse_fail(R"("\ud800x")").message, "unpaired surrogate in \\u escape");
}

TEST(Json, DescribesValuesForMessages) {
    EXPECT_EQ(parse_ok("40").describe(), "40");
    EXPECT_EQ(parse_ok("\"six\"").describe(), "\"six\"");
    EXPECT_EQ(parse_ok("[1]").describe(), "an array");
    EXPECT_EQ(parse_ok("{}").describe(), "an object");
}

}  // namespace
}  // namespace texgraph
