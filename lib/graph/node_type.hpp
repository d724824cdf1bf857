#pragma once
// Node metadata: the single source of truth for the parser, validation, `texgraph nodes`,
// docs/nodes.md and the conformance tests.
//
// A node type is declared once, in its family's file in lib/nodes/, with its name, group,
// description, fields (kind, default, range, doc) and a factory for its block kernel.

#include <array>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graph/diagnostics.hpp"
#include "graph/eval.hpp"

namespace texgraph {

enum class FieldKind {
    Input,    // a constant (number or [r, g, b]) or the id of another node
    Number,   // a real parameter
    Integer,  // an integer parameter
    Bool,
    Enum,    // one of `choices`
    Vector,  // a number (applied to x, y and z) or [x, y, z]
    Stops,   // colour ramp stops: [[position, value-or-[r, g, b]], ...]
    String,  // text, e.g. a file path (relative paths resolve against NodeArgs::base_dir)
};
const char* field_kind_name(FieldKind k);

/// What an Input field accepts.
enum class InputType { Float, Color, Any };
const char* input_type_name(InputType t);

struct RampStop {
    float position = 0.0f;
    std::array<float, 3> color{};
};

struct FieldSpec {
    std::string name;
    FieldKind kind = FieldKind::Number;
    std::string doc;
    InputType input_type = InputType::Any;  // Input fields
    bool required = false;                  // Input and String fields without a default
    std::array<double, 3> default_value{};  // Number, Integer, Bool (0/1), Vector, Input
    int default_channels = 1;               // Input: 1 = float default, 3 = colour default
    std::string default_choice;             // Enum; String (its default, when not required)
    std::vector<std::string> choices;       // Enum
    std::vector<RampStop> default_stops;    // Stops
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
};

/// Field values of one node after validation, given to the kernel factory and the other
/// functions of its NodeType. The compiler sets every declared field (its value or its
/// default), so a read of a name the type does not declare, or declares as another kind, is a
/// programming error: the accessors throw std::logic_error naming the field. NodeRegistry::add
/// runs a type's functions once on its defaults, so such a slip fails when the type is
/// registered (or, on a path the defaults do not take, the first time a node is built).
class NodeArgs {
public:
    /// Number, Integer, Bool and Vector fields.
    double number(const std::string& name) const { return numbers(name)[0]; }
    int integer(const std::string& name) const { return static_cast<int>(numbers(name)[0]); }
    bool flag(const std::string& name) const { return numbers(name)[0] != 0.0; }
    std::array<double, 3> vector(const std::string& name) const { return numbers(name); }
    /// Enum and String fields.
    const std::string& choice(const std::string& name) const;
    const std::string& string(const std::string& name) const { return choice(name); }
    const std::vector<RampStop>& stops(const std::string& name) const;
    const InputRef& input(const std::string& name) const;
    /// Whether the node's type declares a field of this name (of any kind), for code shared
    /// by types that differ in their fields.
    bool has(const std::string& name) const;

    bool tileable = true;  // the graph's "tileable"
    std::string node_id;
    /// Every domain period at which this node will be evaluated (tileable graphs; see
    /// NodeType::input_periods). Lattice noises build their tables for each.
    std::vector<Period> periods;
    /// The highest frequency (cycles per unit of this node's coordinates) among the node's
    /// inputs, from the compiler's frequency analysis (see NodeType::bandwidth): what
    /// fractal nodes compare with a block's spacing.
    double input_bandwidth = 0.0;
    /// The folder of the graph file ("" for graphs compiled from text without a folder):
    /// nodes that read files resolve relative paths against it.
    std::string base_dir;
    /// What NodeType::load returned, for `memory_bytes` and `create`.
    std::shared_ptr<const void> resource;

    // Set by the compiler (and by NodeRegistry::add for its check).
    /// The field's default value.
    void set_default(const FieldSpec& spec);
    void set_numbers(const std::string& name, const std::array<double, 3>& v) { m_numbers[name] = v; }
    void set_choice(const std::string& name, const std::string& v) { m_choices[name] = v; }
    void set_stops(const std::string& name, std::vector<RampStop> v) { m_stops[name] = std::move(v); }
    void set_input(const std::string& name, const InputRef& v) { m_inputs[name] = v; }
    /// The Number, Integer, Bool or Vector field's value, or null when it is not set.
    std::array<double, 3>* find_numbers(const std::string& name);
    /// The Input field's value, to resolve its connection (inserted when not set).
    InputRef& input_ref(const std::string& name) { return m_inputs[name]; }
    /// Every Input field's value, by name.
    const std::map<std::string, InputRef>& inputs() const { return m_inputs; }
    std::map<std::string, InputRef>& inputs() { return m_inputs; }

private:
    const std::array<double, 3>& numbers(const std::string& name) const;

    std::map<std::string, std::array<double, 3>> m_numbers;
    std::map<std::string, std::string> m_choices;  // Enum and String fields
    std::map<std::string, std::vector<RampStop>> m_stops;
    std::map<std::string, InputRef> m_inputs;
};

/// A compiled node: immutable after construction and shared by all threads.
class NodeImpl {
public:
    virtual ~NodeImpl() = default;
    /// Writes the node's value at every point of `block` into `out` (block.n floats per
    /// plane, out.channels() planes).
    virtual void eval(EvalContext& ctx, const Block& block, const Value& out) const = 0;
    /// The same at `scale` times the block's coordinates, whose domain period is `period`.
    /// The default writes the scaled coordinates into a new block and calls eval(); nodes
    /// that can fold the scale into their own arithmetic (lattice noises) override it and
    /// skip that pass. Fractal octaves use it.
    virtual void eval_scaled(EvalContext& ctx, const Block& block, float scale, const Period& period,
                             const Value& out) const;
};

/// Reports a problem with one field of the node being compiled (used by factories and
/// checks for conditions the field ranges cannot express).
class NodeReporter {
public:
    virtual ~NodeReporter() = default;
    virtual void error(const std::string& field, const std::string& message) = 0;
    virtual void warning(const std::string& field, const std::string& message) = 0;
};

struct NodeType {
    std::string name;
    std::string group;
    std::string description;
    std::vector<FieldSpec> fields;
    /// The output type from the validated arguments (for nodes whose type depends on a
    /// field). When empty: `fixed_output` unless it is Any, in which case the widest of
    /// the Any-typed inputs (colour if any of them is a colour).
    std::function<ValueType(const NodeArgs&)> output_type;
    InputType fixed_output = InputType::Float;
    /// False for nodes that cannot tile at all. Nodes that tile only for some field values
    /// warn from `check` instead.
    bool tileable = true;
    /// A pure function of its inputs (no coordinates, no seed): foldable when all inputs
    /// are constants.
    bool coordinate_free = false;
    /// For nodes that move coordinates: the domain periods their inputs see when this node
    /// is evaluated at domain period `own` (an fBm octave i sees own * lacunarity^i). Must
    /// agree with the periods of the blocks the kernel derives. Empty: inputs see `own`.
    std::function<std::vector<Period>(const NodeArgs&, const Period& own)> input_periods;
    /// How many times the node evaluates each of its inputs per point and domain period
    /// (finite differences, samples around the point), for the compiler's cost bound
    /// (CompileOptions::max_evaluations_per_point). Empty: once.
    std::function<double(const NodeArgs&)> input_evaluations;
    /// The highest frequency the node's output holds, in cycles per unit of its own
    /// coordinates, given the highest among its inputs (`inputs`). Empty: `inputs` (nodes
    /// that do not move coordinates or add detail of their own).
    std::function<double(const NodeArgs&, double inputs)> bandwidth;
    /// Bytes of tables the compiled node will hold (lattice noises), for the compiler's
    /// memory budget. Empty: negligible.
    std::function<size_t(const NodeArgs&)> memory_bytes;
    /// Extra validation: runs after field checks, may warn or fail.
    std::function<void(const NodeArgs&, NodeReporter&)> check;
    /// For nodes that read files: runs after a successful `check`, loads what the node
    /// needs and returns it (kept in NodeArgs::resource), or reports an error through the
    /// reporter. Empty: nothing to load.
    std::function<std::shared_ptr<const void>(const NodeArgs&, NodeReporter&)> load;
    /// For nodes that read files: the paths they read (resolved as `load` resolves them),
    /// so that a bake can refuse to write over its own inputs.
    std::function<std::vector<std::string>(const NodeArgs&)> input_files;
    std::function<std::unique_ptr<NodeImpl>(const NodeArgs&)> create;

    const FieldSpec* field(const std::string& n) const;
};

class NodeRegistry {
public:
    /// Adds a type. Throws std::logic_error on a programming error: a duplicate name, or a
    /// function of the type (output_type, check, input_periods, input_evaluations, bandwidth,
    /// memory_bytes, input_files and, for types without `load`, create), run once on the
    /// fields' defaults, reading a field the type does not declare.
    void add(NodeType type);
    const NodeType* find(const std::string& name) const;
    /// Sorted by group, then name.
    std::vector<const NodeType*> all() const;

private:
    std::map<std::string, NodeType> m_types;
};

// Field builders, for concise declarations in lib/nodes/.
FieldSpec input_field(std::string name, InputType type, double default_value, std::string doc);
FieldSpec color_input_field(std::string name, std::array<double, 3> default_value, std::string doc);
FieldSpec required_input(std::string name, InputType type, std::string doc);
FieldSpec number_field(std::string name, double default_value, double min, double max, std::string doc);
FieldSpec integer_field(std::string name, int default_value, int min, int max, std::string doc);
FieldSpec bool_field(std::string name, bool default_value, std::string doc);
FieldSpec enum_field(std::string name, std::string default_choice, std::vector<std::string> choices,
                     std::string doc);
FieldSpec vector_field(std::string name, std::array<double, 3> default_value, double min, double max,
                       std::string doc);
/// A required text field (a file path, say).
FieldSpec string_field(std::string name, std::string doc);
/// An optional text field with a default.
FieldSpec optional_string_field(std::string name, std::string default_value, std::string doc);
FieldSpec seed_field();

/// A number as messages print it: shortest form up to 10 significant digits.
std::string format_field_number(double v);

/// A numeric field's range as "[a, b]", ">= a", "<= b", or "" when unbounded.
std::string field_range_text(const FieldSpec& f);

}  // namespace texgraph
