#include "graph/node_type.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "graph/parameters.hpp"

namespace texgraph {

const char* field_kind_name(FieldKind k) {
    switch (k) {
        case FieldKind::Input:
            return "input";
        case FieldKind::Number:
            return "number";
        case FieldKind::Integer:
            return "integer";
        case FieldKind::Bool:
            return "bool";
        case FieldKind::Enum:
            return "enum";
        case FieldKind::Vector:
            return "vector";
        case FieldKind::Stops:
            return "stops";
        case FieldKind::String:
            return "string";
    }
    return "?";
}

const char* input_type_name(InputType t) {
    switch (t) {
        case InputType::Float:
            return "float";
        case InputType::Color:
            return "color";
        case InputType::Any:
            return "any";
    }
    return "?";
}

const char* value_type_name(ValueType t) { return t == ValueType::Color ? "color" : "float"; }

std::string format_field_number(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string field_range_text(const FieldSpec& f) {
    const bool lo = std::isfinite(f.min), hi = std::isfinite(f.max);
    if (lo && hi) return "[" + format_field_number(f.min) + ", " + format_field_number(f.max) + "]";
    if (lo) return ">= " + format_field_number(f.min);
    if (hi) return "<= " + format_field_number(f.max);
    return "";
}

const FieldSpec* NodeType::field(const std::string& n) const {
    for (const auto& f : fields)
        if (f.name == n) return &f;
    return nullptr;
}

namespace {

[[noreturn]] void undeclared(const NodeArgs& a, const char* kinds, const std::string& name) {
    throw std::logic_error((a.node_id.empty() ? std::string() : "node '" + a.node_id + "': ") +
                           "reads field '" + name + "', which its type does not declare as " + kinds);
}

/// A reporter that keeps nothing: the registration check runs `check` for its reads only.
class DiscardReporter : public NodeReporter {
public:
    void error(const std::string&, const std::string&) override {}
    void warning(const std::string&, const std::string&) override {}
};

/// Runs the type's functions once on its defaults, so that a read of an undeclared field
/// throws here. `load` is not run (it reads files), nor `create` where the type has one
/// (the node would be built without what `load` returns).
void check_field_reads(const NodeType& type) {
    NodeArgs a;
    for (const auto& f : type.fields) a.set_default(f);
    a.periods = {Period{1.0, 1.0, 1.0}};
    DiscardReporter reporter;
    if (type.output_type) type.output_type(a);
    if (type.check) type.check(a, reporter);
    if (type.input_periods) type.input_periods(a, Period{1.0, 1.0, 1.0});
    if (type.input_evaluations) type.input_evaluations(a);
    if (type.bandwidth) type.bandwidth(a, 1.0);
    if (type.memory_bytes) type.memory_bytes(a);
    if (type.input_files) type.input_files(a);
    if (type.create && !type.load) type.create(a);
}

}  // namespace

const std::array<double, 3>& NodeArgs::numbers(const std::string& name) const {
    const auto it = m_numbers.find(name);
    if (it == m_numbers.end()) undeclared(*this, "a number, integer, bool or vector", name);
    return it->second;
}

const std::string& NodeArgs::choice(const std::string& name) const {
    const auto it = m_choices.find(name);
    if (it == m_choices.end()) undeclared(*this, "an enum or string", name);
    return it->second;
}

const std::vector<RampStop>& NodeArgs::stops(const std::string& name) const {
    const auto it = m_stops.find(name);
    if (it == m_stops.end()) undeclared(*this, "stops", name);
    return it->second;
}

const InputRef& NodeArgs::input(const std::string& name) const {
    const auto it = m_inputs.find(name);
    if (it == m_inputs.end()) undeclared(*this, "an input", name);
    return it->second;
}

bool NodeArgs::has(const std::string& name) const {
    return m_numbers.count(name) || m_choices.count(name) || m_stops.count(name) || m_inputs.count(name);
}

std::array<double, 3>* NodeArgs::find_numbers(const std::string& name) {
    const auto it = m_numbers.find(name);
    return it == m_numbers.end() ? nullptr : &it->second;
}

void NodeArgs::set_default(const FieldSpec& spec) {
    switch (spec.kind) {
        case FieldKind::Input: {
            InputRef in;
            in.type = spec.default_channels == 3 ? ValueType::Color : ValueType::Float;
            for (int c = 0; c < 3; ++c) in.constant[c] = static_cast<float>(spec.default_value[c]);
            m_inputs[spec.name] = in;
            break;
        }
        case FieldKind::Enum:
        case FieldKind::String:
            m_choices[spec.name] = spec.default_choice;
            break;
        case FieldKind::Stops:
            m_stops[spec.name] = spec.default_stops;
            break;
        default:
            m_numbers[spec.name] = spec.default_value;
            break;
    }
}

void NodeRegistry::add(NodeType type) {
    const std::string name = type.name;
    if (m_types.count(name)) throw std::logic_error("node type registered twice: " + name);
    try {
        check_field_reads(type);
    } catch (const std::logic_error& e) {
        throw std::logic_error("node type '" + name + "': " + e.what());
    }
    m_types.emplace(name, std::move(type));
}

const NodeType* NodeRegistry::find(const std::string& name) const {
    const auto it = m_types.find(name);
    return it == m_types.end() ? nullptr : &it->second;
}

std::vector<const NodeType*> NodeRegistry::all() const {
    std::vector<const NodeType*> v;
    for (const auto& [name, t] : m_types) v.push_back(&t);
    std::stable_sort(v.begin(), v.end(), [](const NodeType* a, const NodeType* b) {
        return a->group != b->group ? a->group < b->group : a->name < b->name;
    });
    return v;
}

FieldSpec input_field(std::string name, InputType type, double default_value, std::string doc) {
    FieldSpec f;
    f.name = std::move(name);
    f.kind = FieldKind::Input;
    f.input_type = type;
    f.default_value = {default_value, default_value, default_value};
    f.default_channels = 1;
    f.doc = std::move(doc);
    return f;
}

FieldSpec color_input_field(std::string name, std::array<double, 3> default_value, std::string doc) {
    FieldSpec f = input_field(std::move(name), InputType::Color, 0.0, std::move(doc));
    f.default_value = default_value;
    f.default_channels = 3;
    return f;
}

FieldSpec required_input(std::string name, InputType type, std::string doc) {
    FieldSpec f = input_field(std::move(name), type, 0.0, std::move(doc));
    f.required = true;
    return f;
}

FieldSpec number_field(std::string name, double default_value, double min, double max, std::string doc) {
    FieldSpec f;
    f.name = std::move(name);
    f.kind = FieldKind::Number;
    f.default_value = {default_value, default_value, default_value};
    f.min = min;
    f.max = max;
    f.doc = std::move(doc);
    return f;
}

FieldSpec integer_field(std::string name, int default_value, int min, int max, std::string doc) {
    FieldSpec f = number_field(std::move(name), default_value, min, max, std::move(doc));
    f.kind = FieldKind::Integer;
    return f;
}

FieldSpec bool_field(std::string name, bool default_value, std::string doc) {
    FieldSpec f = number_field(std::move(name), default_value ? 1.0 : 0.0, 0, 1, std::move(doc));
    f.kind = FieldKind::Bool;
    return f;
}

FieldSpec enum_field(std::string name, std::string default_choice, std::vector<std::string> choices,
                     std::string doc) {
    FieldSpec f;
    f.name = std::move(name);
    f.kind = FieldKind::Enum;
    f.default_choice = std::move(default_choice);
    f.choices = std::move(choices);
    f.doc = std::move(doc);
    return f;
}

FieldSpec vector_field(std::string name, std::array<double, 3> default_value, double min, double max,
                       std::string doc) {
    FieldSpec f = number_field(std::move(name), 0.0, min, max, std::move(doc));
    f.kind = FieldKind::Vector;
    f.default_value = default_value;
    return f;
}

FieldSpec string_field(std::string name, std::string doc) {
    FieldSpec f;
    f.name = std::move(name);
    f.kind = FieldKind::String;
    f.required = true;
    f.doc = std::move(doc);
    return f;
}

FieldSpec optional_string_field(std::string name, std::string default_value, std::string doc) {
    FieldSpec f = string_field(std::move(name), std::move(doc));
    f.required = false;
    f.default_choice = std::move(default_value);
    return f;
}

FieldSpec seed_field() {
    return integer_field("seed", 0, 0, static_cast<int>(kMaxSeed),
                         "Random seed: the same seed gives the same texture, another seed another one "
                         "(perlin's seed 0 is Perlin's own permutation).");
}

}  // namespace texgraph
