#include "graph/parameters.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "graph/json_checks.hpp"
#include "noise/hash.hpp"

namespace texgraph {

const char* param_type_name(ParamType t) {
    switch (t) {
        case ParamType::Float:
            return "float";
        case ParamType::Integer:
            return "integer";
        case ParamType::Bool:
            return "bool";
        case ParamType::Color:
            return "color";
        case ParamType::Enum:
            return "enum";
        case ParamType::String:
            return "string";
    }
    return "?";
}

bool reserved_parameter_name(std::string_view name) {
    return name == "seed" || name == "type" || name == "path";
}

namespace {

constexpr size_t kMaxEnumValues = 256;
constexpr size_t kMaxStringValue = 4096;

const std::vector<std::string>& type_names() {
    static const std::vector<std::string> names = {"float", "integer", "bool", "color", "enum", "string"};
    return names;
}

bool valid_parameter_name(const std::string& s) {
    if (s.empty() || s.size() > 64) return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    return true;
}

/// What a value of the declaration is: "a number in [0, 1]", "one of \"a\", \"b\"".
std::string expectation(const ParamDecl& d) {
    FieldSpec range;
    range.min = d.min;
    range.max = d.max;
    const std::string r = field_range_text(range);
    const std::string in = r.empty() ? "" : (r[0] == '[' ? " in " : " ") + r;
    switch (d.type) {
        case ParamType::Float:
            return "a number" + in;
        case ParamType::Integer:
            return "an integer" + in;
        case ParamType::Bool:
            return "true or false";
        case ParamType::Color:
            return "a colour [r, g, b]";
        case ParamType::Enum:
            return "one of " + quoted_list(d.values);
        case ParamType::String:
            return "a non-empty string";
    }
    return "?";
}

}  // namespace

std::string check_parameter_value(const ParamDecl& d, const JsonValue& v) {
    const std::string fail = "must be " + expectation(d) + ", got " + json_text(v);
    const auto in_range = [&](double x) { return x >= d.min && x <= d.max; };
    switch (d.type) {
        case ParamType::Float:
            return v.is_number() && in_range(v.number) ? "" : fail;
        case ParamType::Integer:
            return v.is_number() && v.number == std::floor(v.number) && in_range(v.number) ? "" : fail;
        case ParamType::Bool:
            return v.is_bool() ? "" : fail;
        case ParamType::Color:
            return v.is_array() && v.items.size() == 3 &&
                           std::all_of(v.items.begin(), v.items.end(),
                                       [](const JsonValue& c) { return c.is_number(); })
                       ? ""
                       : fail;
        case ParamType::Enum:
            if (v.is_string() && std::find(d.values.begin(), d.values.end(), v.string) != d.values.end())
                return "";
            return fail + (v.is_string() ? did_you_mean(v.string, d.values) : "");
        case ParamType::String:
            if (v.is_string() && v.string.size() > kMaxStringValue)
                return "must be at most " + std::to_string(kMaxStringValue) + " characters long";
            return v.is_string() && !v.string.empty() ? "" : fail;
    }
    return fail;
}

std::vector<ParamDecl> read_parameter_declarations(const JsonValue& params,
                                                   const std::function<void(SourceLoc, std::string)>& error) {
    std::vector<ParamDecl> out;
    if (!params.is_object()) {
        error(params.loc,
              "\"parameters\" must be an object of parameter name -> declaration, got " + params.describe());
        return out;
    }
    if (params.members.size() > kMaxParameters) {
        error(params.loc, "too many parameters: " + std::to_string(params.members.size()) + " (at most " +
                              std::to_string(kMaxParameters) + ")");
        return out;
    }
    static const std::vector<std::string> kKeys = {"type", "default", "min", "max", "values", "description"};
    for (const auto& m : params.members) {
        const std::string& name = m.key;
        const std::string who = "parameter '" + name + "': ";
        if (!valid_parameter_name(name)) {
            error(m.key_loc, "invalid parameter name \"" + name + "\": use letters, digits and '_'");
            continue;
        }
        if (reserved_parameter_name(name)) {
            error(m.key_loc, "parameter name '" + name +
                                 "' is reserved (\"seed\" is the graph's top-level seed, which --set seed=N "
                                 "sets; \"type\" and \"path\" are fields of a graph node)");
            continue;
        }
        const JsonValue& v = m.value;
        if (!v.is_object()) {
            error(v.loc, who + "must be an object {\"type\": ..., \"default\": ...}, got " + v.describe());
            continue;
        }
        bool ok = true;
        for (const auto& k : v.members)
            if (std::find(kKeys.begin(), kKeys.end(), k.key) == kKeys.end()) {
                error(k.key_loc, who + "unknown key \"" + k.key + "\"" + did_you_mean(k.key, kKeys));
                ok = false;
            }
        ParamDecl d;
        d.name = name;
        d.loc = m.key_loc;
        const auto* type = v.find("type");
        if (!type) {
            error(v.loc, who + "has no \"type\" (one of " + quoted_list(type_names()) + ")");
            continue;
        }
        const auto t = std::find(type_names().begin(), type_names().end(),
                                 type->value.is_string() ? type->value.string : std::string());
        if (t == type_names().end()) {
            error(type->value.loc,
                  who + "\"type\" must be one of " + quoted_list(type_names()) + ", got " +
                      type->value.describe() +
                      (type->value.is_string() ? did_you_mean(type->value.string, type_names()) : ""));
            continue;
        }
        d.type = static_cast<ParamType>(t - type_names().begin());
        const bool numeric = d.type == ParamType::Float || d.type == ParamType::Integer;
        for (const char* key : {"min", "max"}) {
            const auto* b = v.find(key);
            if (!b) continue;
            if (!numeric) {
                error(b->key_loc, who + "\"" + key + "\" applies to float and integer parameters, not " +
                                      param_type_name(d.type));
                ok = false;
            } else if (!b->value.is_number() ||
                       (d.type == ParamType::Integer && b->value.number != std::floor(b->value.number))) {
                error(b->value.loc, who + "\"" + key + "\" must be " +
                                        (d.type == ParamType::Integer ? "an integer" : "a number") +
                                        ", got " + b->value.describe());
                ok = false;
            } else {
                (key[1] == 'i' ? d.min : d.max) = b->value.number;
            }
        }
        if (ok && d.min > d.max) {
            error(v.find("min")->value.loc, who + "\"min\" (" + format_field_number(d.min) +
                                                ") must not be above \"max\" (" + format_field_number(d.max) +
                                                ")");
            ok = false;
        }
        const auto* values = v.find("values");
        if (d.type == ParamType::Enum) {
            if (!values) {
                error(v.loc, who + "an enum needs \"values\": [\"a\", \"b\", ...]");
                continue;
            }
            const JsonValue& a = values->value;
            if (!a.is_array() || a.items.empty() || a.items.size() > kMaxEnumValues) {
                error(a.loc,
                      who + "\"values\" must be an array of 1 to " + std::to_string(kMaxEnumValues) +
                          " strings, got " +
                          (a.is_array() ? std::to_string(a.items.size()) + " elements" : a.describe()));
                continue;
            }
            std::set<std::string> seen;
            for (const auto& item : a.items) {
                if (!item.is_string() || item.string.empty()) {
                    error(item.loc,
                          who + "each of \"values\" must be a non-empty string, got " + item.describe());
                    ok = false;
                } else if (!seen.insert(item.string).second) {
                    error(item.loc, who + "\"values\" lists \"" + item.string + "\" twice");
                    ok = false;
                } else {
                    d.values.push_back(item.string);
                }
            }
        } else if (values) {
            error(values->key_loc,
                  who + "\"values\" applies to enum parameters, not " + param_type_name(d.type));
            ok = false;
        }
        if (const auto* desc = v.find("description")) {
            if (desc->value.is_string()) {
                d.description = desc->value.string;
            } else {
                error(desc->value.loc,
                      who + "\"description\" must be a string, got " + desc->value.describe());
                ok = false;
            }
        }
        const auto* def = v.find("default");
        if (!def) {
            error(v.loc, who + "has no \"default\"");
            continue;
        }
        if (!ok) continue;
        if (const std::string why = check_parameter_value(d, def->value); !why.empty()) {
            error(def->value.loc, who + "\"default\" " + why);
            continue;
        }
        d.default_value = def->value;
        out.push_back(std::move(d));
    }
    return out;
}

std::optional<JsonValue> parse_parameter_text(const ParamDecl& d, const std::string& text,
                                              std::string& error) {
    if (text.size() > kMaxStringValue) {
        error = "must be at most " + std::to_string(kMaxStringValue) + " characters long";
        return std::nullopt;
    }
    JsonError err;
    std::optional<JsonValue> v = parse_json(text, err, 4);
    if (d.type == ParamType::Enum || d.type == ParamType::String) {
        if (!v || !v->is_string()) {
            v = JsonValue{};
            v->kind = JsonValue::Kind::String;
            v->string = text;
        }
    } else if (!v) {
        error = "must be " + expectation(d) + ", got '" + text + "'";
        return std::nullopt;
    }
    v->loc = {};
    for (auto& item : v->items) item.loc = {};
    error = check_parameter_value(d, *v);
    if (!error.empty()) return std::nullopt;
    return v;
}

bool parameter_fits_field(ParamType t, const FieldSpec& f) {
    const bool number = t == ParamType::Float || t == ParamType::Integer;
    switch (f.kind) {
        case FieldKind::Input:
            return number || (t == ParamType::Color && f.input_type != InputType::Float);
        case FieldKind::Number:
        case FieldKind::Vector:
            return number;
        case FieldKind::Integer:
            return t == ParamType::Integer;
        case FieldKind::Bool:
            return t == ParamType::Bool;
        case FieldKind::Enum:
            return t == ParamType::Enum || t == ParamType::String;
        case FieldKind::String:
            return t == ParamType::String;
        case FieldKind::Stops:
            return false;
    }
    return false;
}

std::string field_parameter_types(const FieldSpec& f) {
    switch (f.kind) {
        case FieldKind::Input:
            return f.input_type == InputType::Float
                       ? "a float (a parameter of type float or integer)"
                       : "a float or a colour (a parameter of type float, integer "
                         "or color)";
        case FieldKind::Number:
            return "a number (a parameter of type float or integer)";
        case FieldKind::Vector:
            return "a number or [x, y, z] (a parameter of type float or integer, or one per component)";
        case FieldKind::Integer:
            return "an integer (a parameter of type integer)";
        case FieldKind::Bool:
            return "true or false (a parameter of type bool)";
        case FieldKind::Enum:
            return "one of its choices (a parameter of type enum or string)";
        case FieldKind::String:
            return "a string (a parameter of type string)";
        case FieldKind::Stops:
            return "ramp stops (parameters may give the positions and values inside them, not the whole "
                   "list)";
    }
    return "?";
}

std::optional<std::string_view> parameter_reference(std::string_view s) {
    if (s.empty() || s[0] != '$' || (s.size() > 1 && s[1] == '$')) return std::nullopt;
    return s.substr(1);
}

bool has_parameter_syntax(const JsonValue& v) {
    if (v.is_string()) return !v.string.empty() && v.string[0] == '$';
    if (v.is_array())
        return std::any_of(v.items.begin(), v.items.end(),
                           [](const JsonValue& i) { return has_parameter_syntax(i); });
    return false;
}

std::string json_text(const JsonValue& v) {
    switch (v.kind) {
        case JsonValue::Kind::Number:
            return format_field_number(v.number);
        case JsonValue::Kind::Array: {
            if (v.items.size() > 8) return "an array of " + std::to_string(v.items.size()) + " elements";
            std::string s = "[";
            for (size_t i = 0; i < v.items.size(); ++i) s += (i ? ", " : "") + json_text(v.items[i]);
            return s + "]";
        }
        default:
            return v.describe();
    }
}

std::optional<uint64_t> parse_seed(const JsonValue& v) {
    if (!v.is_number() || v.number != std::floor(v.number) || v.number < 0 ||
        v.number > static_cast<double>(kMaxSeed))
        return std::nullopt;
    return static_cast<uint64_t>(v.number);
}

uint32_t derive_seed(uint64_t graph_seed, std::string_view key, uint64_t own_seed) {
    const uint64_t h = noise::hash_string(key.data(), key.size());  // FNV-1a of the key
    const uint64_t x = noise::mix64(noise::mix64(graph_seed ^ 0x7465786772617068ull) ^ h) ^
                       noise::mix64(own_seed + 0x5eed5eed5eedull);
    return static_cast<uint32_t>(noise::mix64(x) & static_cast<uint64_t>(kMaxSeed));
}

}  // namespace texgraph
