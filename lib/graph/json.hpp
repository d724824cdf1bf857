#pragma once
// A JSON reader that keeps the source location of every key and value.
//
// nlohmann-json (used for everything texgraph writes) does not report where a value stood
// in the text, and every graph-file error must name its line and column; this small
// recursive-descent reader does. It accepts RFC 8259 JSON, rejects duplicate object keys,
// bounds nesting depth (so hostile input cannot exhaust the stack) and never throws.

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "graph/diagnostics.hpp"

namespace texgraph {

struct JsonMember;

class JsonValue {
public:
    enum class Kind { Null, Bool, Number, String, Array, Object };

    Kind kind = Kind::Null;
    SourceLoc loc;  // where the value starts
    bool boolean = false;
    double number = 0.0;
    bool integral = false;  // written without fraction or exponent
    std::string string;
    std::vector<JsonValue> items;  // Array
    using Member = JsonMember;
    std::vector<JsonMember> members;  // Object, in file order

    bool is_null() const { return kind == Kind::Null; }
    bool is_bool() const { return kind == Kind::Bool; }
    bool is_number() const { return kind == Kind::Number; }
    bool is_string() const { return kind == Kind::String; }
    bool is_array() const { return kind == Kind::Array; }
    bool is_object() const { return kind == Kind::Object; }

    /// The member with this key, or null if absent (objects only).
    const Member* find(std::string_view key) const;

    /// A short description for messages: `40`, `"six"`, `an array`, `an object`.
    std::string describe() const;
};

struct JsonMember {
    std::string key;
    SourceLoc key_loc;
    JsonValue value;
};

struct JsonError {
    SourceLoc loc;
    std::string message;
};

/// Parses text. On failure returns nullopt and fills err with the first syntax error.
std::optional<JsonValue> parse_json(std::string_view text, JsonError& err, int max_depth = 64);

}  // namespace texgraph
