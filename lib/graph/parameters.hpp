#pragma once
// Exposed parameters and graph seeds: the pieces of the compiler that do not need its state.
//
// A graph declares top-level "parameters" (name -> {type, default, min, max, values,
// description}); a node field refers to one with the string "$name", as the whole value or
// as an element of an array in it. The compiler substitutes the parameter's value (its
// default, an override, or a sub-graph instance's field) and then validates the field as if
// the value had been written there. See docs/graph-format.md, "Parameters" and "Seeds".

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "graph/json.hpp"
#include "graph/node_type.hpp"

namespace texgraph {

enum class ParamType { Float, Integer, Bool, Color, Enum, String };
/// "float", "integer", "bool", "color", "enum", "string": the names graph files use.
const char* param_type_name(ParamType t);

/// One declared parameter, validated.
struct ParamDecl {
    std::string name;
    SourceLoc loc;  // of its key in "parameters"
    ParamType type = ParamType::Float;
    JsonValue default_value;                                // fits the declaration
    double min = -std::numeric_limits<double>::infinity();  // Float, Integer
    double max = std::numeric_limits<double>::infinity();
    std::vector<std::string> values;  // Enum
    std::string description;
};

/// At most this many parameters per graph file.
inline constexpr size_t kMaxParameters = 256;
/// Names a parameter may not take: the fields of a `graph` node, and the graph seed.
bool reserved_parameter_name(std::string_view name);

/// Reads a "parameters" object. Every problem goes to `error(loc, message)`; declarations
/// with problems are left out of the result.
std::vector<ParamDecl> read_parameter_declarations(const JsonValue& parameters,
                                                   const std::function<void(SourceLoc, std::string)>& error);

/// "" when `v` fits the declaration (type, range, enum values), else what it must be:
/// "must be a number in [0, 1], got 2".
std::string check_parameter_value(const ParamDecl& decl, const JsonValue& v);

/// An override's text as a value of the declaration: JSON (`0.4`, `true`, `[1, 0.5, 0]`), or
/// for enum and string parameters also the bare text (`rings` for "rings"). Checked with
/// check_parameter_value; nullopt with `error` set ("must be ..., got ...") otherwise.
std::optional<JsonValue> parse_parameter_text(const ParamDecl& decl, const std::string& text,
                                              std::string& error);

/// Whether a parameter of type `t` may be the whole value of field `f`.
bool parameter_fits_field(ParamType t, const FieldSpec& f);
/// What a field accepts from a parameter, for messages: "an integer (a parameter of type
/// integer)".
std::string field_parameter_types(const FieldSpec& f);

/// If `s` is a parameter reference ("$name", not "$$..."), the name.
std::optional<std::string_view> parameter_reference(std::string_view s);
/// Whether `v` holds a reference or a "$$" escape anywhere (it or an element of an array).
bool has_parameter_syntax(const JsonValue& v);

/// A value as JSON text for messages: 0.4, true, "rings", [1, 0.5, 0].
std::string json_text(const JsonValue& v);

/// The graph seed range, and a node's seed derived from it: a hash of the graph seed, the
/// key (the node's id) and the node's own seed, in [0, kMaxSeed]. Pure and
/// platform-independent.
inline constexpr int64_t kMaxSeed = 2147483647;
/// A seed as graph files write it: an integer in [0, kMaxSeed]; nullopt for anything else.
std::optional<uint64_t> parse_seed(const JsonValue& v);
uint32_t derive_seed(uint64_t graph_seed, std::string_view key, uint64_t own_seed);

}  // namespace texgraph
