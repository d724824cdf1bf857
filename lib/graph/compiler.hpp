#pragma once
// The compiler's private interface (only lib/graph/ includes it): the state one compile()
// carries from a graph file to a Program, and the stages that read and change it.
//
// Common principles:
// - Compiler::run() (compiler.cpp) calls the stages in this order, each defined in its own file:
//     1. the file header: version, "tileable", "seed", "parameters"      compile_header.cpp
//     2. parameter overrides and "$name" substitution                    compile_parameters.cpp
//     3. the nodes and their fields, decoded into NodeArgs               compile_fields.cpp
//        sub-graph nodes: "inputs", their files read, nodes inlined       subgraph.cpp
//     4. connections, cycles and chain depth, types                      analysis.cpp
//     5. "outputs" and "pack"                                            compile_outputs.cpp
//     6. each node type's check(), then files loaded for the used nodes  compiler.cpp
//     7. tiling periods and cost bounds                                  analysis.cpp
//     8. program nodes built, constant sub-graphs folded                 fold.cpp
//     9. the graph cut at its raster nodes into stages                   compile_stages.cpp
//   A sub-graph's input becomes a node of an internal type (graph_input.cpp).
// - Every stage reports every problem it finds through error() and goes on where it can:
//   nodes with errors are marked !ok and later stages skip them; run() stops before the
//   stages that read files (6) and build (8) when errors were reported.
// - The graph file is never changed: one GraphFile may be compiled with several option sets.
// - A new stage is a member function declared here, defined in a file of its own and called
//   from run(); its state is a member here.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "graph/parameters.hpp"
#include "graph/program.hpp"

namespace texgraph {

/// " in [a, b]", " >= a", " <= b" or "": a field's range for messages.
std::string range_text(const FieldSpec& f);
/// Whether `s` may be a node id or an output name: 1 to 128 letters, digits, '_', '-', '.'.
bool valid_name(const std::string& s);
/// "FILE:LINE:COLUMN".
std::string loc_text(const std::string& file, SourceLoc loc);
/// The id a connection written as `written` in a file whose node ids have `prefix` names.
/// '/' is in no id, so "rock/base" names no node (not a sub-graph's inside): it gets a
/// leading '/' that no prefixed id has.
std::string connection_target(const std::string& prefix, const std::string& written);

// One node of the file while compiling.
struct PendingNode {
    std::string id;          // unique in the compile: a sub-graph's nodes have "instance/" prefixes
    std::string display_id;  // as its file names it
    std::string file;        // its sub-graph file, for messages; "" for the compiled file
    int scope = 0;           // Compiler::m_scopes index of its file
    SourceLoc loc;
    const NodeType* type = nullptr;  // null if unknown: connections to it are not re-reported
    std::string type_name;           // for messages when type is null (a failed sub-graph node)
    NodeArgs args;
    struct Connection {
        std::string field;
        std::string target;  // an id in Compiler::m_index
        SourceLoc loc;
        InputType expects;
        std::string written = {};  // the id as the file writes it
        /// Set for a sub-graph node's field that connects one of the sub-graph's inputs: the
        /// scope the field is written in and the sub-graph node's id there. Errors about the
        /// connection name that node and file; the connection resolves in that scope.
        int scope = -1;
        std::string via = {};
    };
    std::vector<Connection> connections;
    std::map<std::string, SourceLoc> field_locs;
    bool ok = true;  // fields valid
    /// One of a sub-graph's inputs: its value is the connection or constant the sub-graph
    /// node gives it, else the input's default.
    bool graph_input = false;
    ValueType output = ValueType::Float;
    bool typed = false;
    int program_index = -1;
};

// A sub-graph input, as the graph file declares it in "inputs".
struct InputDecl {
    std::string name;
    SourceLoc loc;  // of its key in "inputs"
    ValueType type = ValueType::Float;
    JsonValue default_value;  // a number, [r, g, b] or a node id of the file
};

/// The internal node type a sub-graph input of type `t` becomes (graph_input.cpp): it copies
/// its one input, and is built only to broadcast a float into a colour input.
const NodeType& graph_input_type(ValueType t);

class Compiler {
public:
    Compiler(const GraphFile& file, const NodeRegistry& registry, Diagnostics& diags,
             const CompileOptions& options)
        : m_file(file), m_registry(registry), m_diags(diags), m_options(options) {}

    std::unique_ptr<Program> run();

private:
    const GraphFile& m_file;
    const NodeRegistry& m_registry;
    Diagnostics& m_diags;
    const CompileOptions& m_options;
    bool m_tileable = true;
    std::vector<PendingNode> m_nodes;
    std::map<std::string, int> m_index;
    std::unique_ptr<Program> m_program = std::make_unique<Program>();

    // One graph file being read: the compiled file (scope 0) or a sub-graph node's file.
    struct Scope {
        const JsonValue* root = nullptr;
        std::string file;                // for messages: "" for the compiled file, else the sub-graph's path
        std::string dir;                 // relative paths in the file resolve against it
        std::string prefix;              // of its nodes' ids: "" or "rock/", "rock/inner/", ...
        std::vector<std::string> chain;  // canonical paths: the including files, then this one
        std::vector<std::string> chain_names;  // the same, for messages
        std::vector<ParamDecl> params;
        std::set<std::string> bad_params;  // declared with errors (already reported)
        std::vector<InputDecl> inputs;
        std::set<std::string> bad_inputs;  // declared with errors (already reported)
        /// Input nodes as the sub-graph node's fields give them (their value read, their
        /// connections made), by input name; the others take their defaults.
        std::map<std::string, PendingNode> given_inputs;
        const InputDecl* input(const std::string& name) const {
            for (const auto& d : inputs)
                if (d.name == name) return &d;
            return nullptr;
        }
        struct Bound {
            JsonValue value;
            std::string origin;  // "its default", "set by --set", "set by node 'rock' at a.json:3:7"
        };
        std::map<std::string, Bound> values;
        std::set<std::string> used;
        std::optional<uint64_t> seed;    // derivation of node seeds is on when set
        std::vector<std::string> names;  // what its connections may name, for suggestions
        const ParamDecl* param(const std::string& name) const {
            for (const auto& p : params)
                if (p.name == name) return &p;
            return nullptr;
        }
    };
    std::vector<std::unique_ptr<Scope>> m_scopes;
    int m_scope = 0;            // the scope being read, for errors that name no node
    size_t m_scope_errors = 0;  // errors raised in sub-graph files (before de-duplication)
    int m_node_count = 0;       // nodes read so far, sub-graph nodes included
    // Parsed sub-graph files by canonical path (one file used by many nodes is read once).
    struct SubFile {
        std::optional<JsonValue> root;
        std::string error;
    };
    std::map<std::string, std::unique_ptr<SubFile>> m_subfiles;
    // A sub-graph node that inlined its file.
    struct Instance {
        std::string id;
        SourceLoc loc;
        int scope = 0;              // of the file it is declared in
        size_t first = 0, end = 0;  // its nodes in m_nodes
        std::vector<std::string> outputs;
    };
    std::vector<Instance> m_instances;
    // The parameter references of the field being read: errors at their locations say which
    // parameter gave the value.
    struct Reference {
        SourceLoc loc;
        std::string note;
    };
    std::vector<Reference> m_refs;

    /// Adds a diagnostic at `loc`, naming node `n` (its id as its file writes it, its type,
    /// its file) and `field`; null `n`: the file of the scope being read. A location a
    /// parameter's value was substituted at gets a note of which parameter gave it.
    void error(SourceLoc loc, const PendingNode* n, const std::string& field, std::string message,
               Severity sev = Severity::Error);
    /// The node a connection's errors name: `n`, or the sub-graph node whose field it is.
    PendingNode as_written(const PendingNode& n, const PendingNode::Connection& c) const;

    // compile_header.cpp: the compiled file's scope (scope 0), then its header, overrides
    // and nodes; read_header() reads any scope's header keys.
    void read_top_level();
    void read_header(int scope);

    // compile_parameters.cpp: overrides set scope 0's parameter values and seed;
    // substitute() writes into `out` the value `v` stands for, its "$name" references
    // replaced (false, with the error reported, when one cannot be).
    void apply_overrides();
    bool substitute(PendingNode& n, const FieldSpec& spec, const JsonValue& v, JsonValue& out, bool whole);

    // compile_fields.cpp: a scope's "nodes" into m_nodes, each field into the node's
    // NodeArgs or its connections (resolved later).
    void read_nodes(int scope);
    void read_node(const JsonValue::Member& m, int scope);
    void read_field(PendingNode& n, const FieldSpec& spec, const JsonValue& v);

    // subgraph.cpp: a sub-graph node's file read into a new scope and its nodes inlined;
    // the scope's "inputs" become nodes of graph_input_type().
    void read_input_declarations(int scope, const JsonValue& inputs);
    void add_inputs(int scope);
    void read_instance(const JsonValue::Member& m, PendingNode& n);
    std::vector<std::pair<std::string, std::string>> read_subgraph_outputs(int scope);

    // analysis.cpp. topological_order() gives producers before consumers (nodes on a cycle
    // included, marked !ok); used_nodes() says which nodes some output reaches.
    bool resolve_connections();
    std::vector<int> topological_order();
    void infer_types(const std::vector<int>& order);
    std::vector<bool> used_nodes();
    void analyse_periods(const std::vector<int>& order, const std::vector<bool>& used);
    void check_costs(const std::vector<int>& order, const std::vector<bool>& used);

    // compile_outputs.cpp: "outputs" into m_output_specs, then "pack" into m_packs.
    void read_outputs(const JsonValue& outputs);
    void read_pack(const JsonValue& root);
    bool read_pack_channel(const std::string& pack, const JsonValue::Member& m, PackChannel& ch);

    // fold.cpp: m_program's nodes and outputs from the used nodes, in `order`.
    void build(const std::vector<int>& order, const std::vector<bool>& used);
    /// A block of kMaxBlock copies of each of v's three channels, owned by m_program.
    const float* constant_block(const std::array<float, 3>& v);

    // compile_stages.cpp: the built program's raster nodes (graph/stage.hpp) into its
    // StagePlan; a program without any keeps none.
    void cut_stages();

    struct OutputSpec {
        std::string name;
        std::string node;
        SourceLoc loc;
        std::optional<ColorSpace> color_space;
        std::optional<BitDepth> bit_depth;
        std::optional<NormalConvention> normal_convention;
    };
    std::vector<OutputSpec> m_output_specs;
    std::vector<PackedImage> m_packs;
};

}  // namespace texgraph
