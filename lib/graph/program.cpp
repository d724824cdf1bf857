#include "graph/program.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include "graph/parameters.hpp"
#include "graph/subgraph.hpp"

namespace texgraph {

const char* color_space_name(ColorSpace c) { return c == ColorSpace::Srgb ? "srgb" : "linear"; }

const ProgramOutput* Program::output(std::string_view name) const {
    for (const auto& o : m_outputs)
        if (o.name == name) return &o;
    return nullptr;
}

const PackedImage* Program::pack(std::string_view name) const {
    for (const auto& p : m_packs)
        if (p.name == name) return &p;
    return nullptr;
}

std::optional<GraphFile> parse_graph(std::string_view text, std::string path, Diagnostics& diags) {
    JsonError err;
    auto root = parse_json(text, err);
    if (!root) {
        diags.error(err.loc, err.message);
        return std::nullopt;
    }
    return GraphFile{std::move(path), std::move(*root)};
}

namespace {

std::string suggest(const std::string& word, const std::vector<std::string>& candidates) {
    return did_you_mean(word, candidates);
}

/// " in [a, b]", " >= a", " <= b" or "", for messages.
std::string range_text(const FieldSpec& f) {
    const std::string r = field_range_text(f);
    if (r.empty()) return "";
    return (r[0] == '[' ? " in " : " ") + r;
}

bool valid_name(const std::string& s) {
    if (s.empty() || s.size() > 128) return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
    return true;
}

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

constexpr size_t kMaxInputs = 256;

// The node a sub-graph input becomes. build() drops it where its value has the declared
// type (consumers then read the connected node or the constant directly, as if it had been
// written in their field); it is evaluated only to broadcast a float into a colour input.
class GraphInputImpl : public NodeImpl {
public:
    explicit GraphInputImpl(const InputRef& in) : m_in(in) {}
    void eval(EvalContext& ctx, const Block& block, const Value& out) const override {
        const Value v = ctx.input(m_in, block);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), block.n, out.mutable_plane(c));
    }

private:
    InputRef m_in;
};

const NodeType& graph_input_type(ValueType t) {
    auto make = [](ValueType v) {
        NodeType type;
        type.name = "input";
        type.description = "A sub-graph's input (internal: not a node type of graph files).";
        type.fixed_output = v == ValueType::Color ? InputType::Color : InputType::Float;
        type.coordinate_free = true;
        type.create = [](const NodeArgs& args) -> std::unique_ptr<NodeImpl> {
            return std::make_unique<GraphInputImpl>(args.m_inputs.begin()->second);
        };
        return type;
    };
    static const NodeType kFloat = make(ValueType::Float), kColor = make(ValueType::Color);
    return t == ValueType::Color ? kColor : kFloat;
}

bool valid_input_name(const std::string& s) {
    if (s.empty() || s.size() > 64) return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    return true;
}

/// The field a sub-graph node's input field is.
FieldSpec field_for_input(const InputDecl& d) {
    FieldSpec f;
    f.name = d.name;
    f.kind = FieldKind::Input;
    f.input_type = d.type == ValueType::Color ? InputType::Color : InputType::Float;
    return f;
}

}  // namespace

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

    void error(SourceLoc loc, const PendingNode* n, const std::string& field, std::string message,
               Severity sev = Severity::Error) {
        Diagnostic d;
        d.severity = sev;
        d.loc = loc;
        if (n) {
            d.node = n->display_id.empty() ? n->id : n->display_id;
            d.node_type = n->type ? n->type->name : n->type_name;
            d.file = n->file;
        } else if (!m_scopes.empty()) {
            d.file = m_scopes[static_cast<size_t>(m_scope)]->file;
        }
        for (const auto& r : m_refs)
            if (r.loc.line == loc.line && r.loc.column == loc.column) {
                message += r.note;
                break;
            }
        d.field = field;
        d.message = std::move(message);
        if (sev == Severity::Error && !d.file.empty()) ++m_scope_errors;
        m_diags.add(std::move(d));
    }

    void read_top_level();
    void read_header(int scope);
    void apply_overrides();
    void read_nodes(int scope);
    void read_input_declarations(int scope, const JsonValue& inputs);
    void add_inputs(int scope);
    PendingNode as_written(const PendingNode& n, const PendingNode::Connection& c) const;
    bool substitute(PendingNode& n, const FieldSpec& spec, const JsonValue& v, JsonValue& out, bool whole);
    void read_instance(const JsonValue::Member& m, PendingNode& n);
    std::vector<std::pair<std::string, std::string>> read_subgraph_outputs(int scope);
    void read_node(const JsonValue::Member& m, int scope);
    void read_field(PendingNode& n, const FieldSpec& spec, const JsonValue& v);
    void set_default(PendingNode& n, const FieldSpec& spec);
    bool resolve_connections();
    std::vector<int> topological_order();
    void infer_types(const std::vector<int>& order);
    void read_outputs(const JsonValue& outputs);
    void read_pack(const JsonValue& root);
    bool read_pack_channel(const std::string& pack, const JsonValue::Member& m, PackChannel& ch);
    std::vector<bool> used_nodes();
    void analyse_periods(const std::vector<int>& order, const std::vector<bool>& used);
    void check_costs(const std::vector<int>& order, const std::vector<bool>& used);
    void build(const std::vector<int>& order, const std::vector<bool>& used);
    const float* constant_block(const std::array<float, 3>& v);
    struct OutputSpec {
        std::string name;
        std::string node;
        SourceLoc loc;
        std::optional<ColorSpace> color_space;
        std::string bit_depth;
        std::optional<NormalConvention> normal_convention;
    };
    std::vector<OutputSpec> m_output_specs;
    std::vector<PackedImage> m_packs;
};

void Compiler::read_top_level() {
    const JsonValue& root = m_file.root;
    if (!root.is_object()) {
        error(root.loc, nullptr, "", "a graph file must be a JSON object, got " + root.describe());
        return;
    }
    auto top = std::make_unique<Scope>();
    top->root = &root;
    top->dir = std::filesystem::path(m_file.path).parent_path().string();
    std::error_code ec;
    const auto canonical = std::filesystem::weakly_canonical(m_file.path, ec);
    top->chain.push_back(ec ? m_file.path : canonical.string());
    top->chain_names.push_back(m_file.path);
    m_scopes.push_back(std::move(top));
    read_header(0);
    apply_overrides();
    read_nodes(0);
}

void Compiler::read_header(int si) {
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    const JsonValue& root = *scope.root;
    const bool top = si == 0;
    static const std::vector<std::string> kKeys = {"texgraph",    "tileable",   "nodes",  "outputs", "name",
                                                   "description", "parameters", "inputs", "seed",    "pack"};
    for (const auto& m : root.members)
        if (std::find(kKeys.begin(), kKeys.end(), m.key) == kKeys.end())
            error(m.key_loc, nullptr, "", "unknown top-level key \"" + m.key + "\"" + suggest(m.key, kKeys));

    const auto* version = root.find("texgraph");
    if (!version)
        error(root.loc, nullptr, "", "missing \"texgraph\": 1 (the file format version)");
    else if (!version->value.is_number() || version->value.number != 1.0)
        error(version->value.loc, nullptr, "",
              "unsupported file format version " + version->value.describe() + " (expected 1)");

    // A sub-graph tiles as the graph using it does: its own "tileable" is only checked.
    if (const auto* t = root.find("tileable")) {
        if (!t->value.is_bool())
            error(t->value.loc, nullptr, "",
                  "\"tileable\" must be true or false, got " + t->value.describe());
        else if (top)
            m_tileable = t->value.boolean;
    }
    for (const char* key : {"name", "description"})
        if (const auto* s = root.find(key); s && !s->value.is_string())
            error(s->value.loc, nullptr, "",
                  std::string("\"") + key + "\" must be a string, got " + s->value.describe());

    // A sub-graph's own seed applies when it is baked on its own; used as a node, the node
    // gives it one (read_instance).
    if (const auto* seed = root.find("seed")) {
        const JsonValue& v = seed->value;
        if (!v.is_number() || v.number != std::floor(v.number) || v.number < 0 ||
            v.number > static_cast<double>(kMaxSeed))
            error(
                v.loc, nullptr, "",
                "\"seed\" must be an integer in [0, " + std::to_string(kMaxSeed) + "], got " + v.describe());
        else if (top)
            scope.seed = static_cast<uint64_t>(v.number);
    }
    if (const auto* params = root.find("parameters")) {
        scope.params = read_parameter_declarations(params->value, [&](SourceLoc loc, std::string message) {
            error(loc, nullptr, "", std::move(message));
        });
        if (params->value.is_object())
            for (const auto& m : params->value.members)
                if (!scope.param(m.key)) scope.bad_params.insert(m.key);
    }
    for (const auto& p : scope.params) scope.values[p.name] = {p.default_value, "its default"};
    if (const auto* inputs = root.find("inputs")) read_input_declarations(si, inputs->value);
}

void Compiler::read_input_declarations(int si, const JsonValue& inputs) {
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    if (!inputs.is_object()) {
        error(inputs.loc, nullptr, "",
              "\"inputs\" must be an object of input name -> {\"type\": \"float\" or \"color\", "
              "\"default\": ...}, got " +
                  inputs.describe());
        return;
    }
    if (inputs.members.size() > kMaxInputs) {
        error(inputs.loc, nullptr, "",
              "too many inputs: " + std::to_string(inputs.members.size()) + " (at most " +
                  std::to_string(kMaxInputs) + ")");
        return;
    }
    static const std::vector<std::string> kKeys = {"type", "default", "description"};
    for (const auto& m : inputs.members) {
        const std::string who = "input '" + m.key + "': ";
        scope.bad_inputs.insert(m.key);  // until it is read without errors
        if (!valid_input_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "invalid input name \"" + m.key + "\": use letters, digits and '_'");
            continue;
        }
        if (reserved_parameter_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "input name '" + m.key +
                      "' is reserved (\"type\", \"path\" and \"seed\" are fields of a graph node)");
            continue;
        }
        if (const ParamDecl* p = scope.param(m.key); p || scope.bad_params.count(m.key)) {
            error(m.key_loc, nullptr, "",
                  "input '" + m.key +
                      "' has the name of a parameter (both are fields of a graph node using this file)");
            continue;
        }
        const JsonValue& v = m.value;
        if (!v.is_object()) {
            error(v.loc, nullptr, "",
                  who + "must be an object {\"type\": \"float\" or \"color\", \"default\": ...}, got " +
                      v.describe());
            continue;
        }
        bool ok = true;
        for (const auto& f : v.members)
            if (std::find(kKeys.begin(), kKeys.end(), f.key) == kKeys.end()) {
                error(f.key_loc, nullptr, "", who + "unknown key \"" + f.key + "\"" + suggest(f.key, kKeys));
                ok = false;
            }
        InputDecl d;
        d.name = m.key;
        d.loc = m.key_loc;
        const auto* type = v.find("type");
        if (!type) {
            error(v.loc, nullptr, "", who + "has no \"type\" (\"float\" or \"color\")");
            ok = false;
        } else if (type->value.is_string() &&
                   (type->value.string == "float" || type->value.string == "color")) {
            d.type = type->value.string == "color" ? ValueType::Color : ValueType::Float;
        } else {
            error(type->value.loc, nullptr, "",
                  who + "\"type\" must be \"float\" or \"color\", got " + type->value.describe() +
                      (type->value.is_string() ? suggest(type->value.string, {"float", "color"}) : ""));
            ok = false;
        }
        if (const auto* s = v.find("description"); s && !s->value.is_string()) {
            error(s->value.loc, nullptr, "",
                  who + "\"description\" must be a string, got " + s->value.describe());
            ok = false;
        }
        const auto* def = v.find("default");
        if (!def) {
            error(v.loc, nullptr, "",
                  who +
                      "has no \"default\" (a constant, or the id of a node of this file, used when the "
                      "input is not connected)");
            ok = false;
        } else if (ok) {
            const JsonValue& x = def->value;
            const bool colour = x.is_array() && x.items.size() == 3 &&
                                std::all_of(x.items.begin(), x.items.end(), [](const JsonValue& i) {
                                    return i.is_number() && std::isfinite(static_cast<float>(i.number));
                                });
            const bool number = x.is_number() && std::isfinite(static_cast<float>(x.number));
            if (!(number || (colour && d.type == ValueType::Color) || (x.is_string() && !x.string.empty()))) {
                error(x.loc, nullptr, "",
                      who + "\"default\" must be " +
                          (d.type == ValueType::Color ? "a number, [r, g, b]" : "a number") +
                          " (within the float range) or the id of a node of this file, got " +
                          (colour ? "a colour [r, g, b] for a float input" : x.describe()));
                ok = false;
            }
            d.default_value = x;
        }
        if (!ok) continue;
        scope.bad_inputs.erase(m.key);
        scope.inputs.push_back(std::move(d));
    }
}

void Compiler::add_inputs(int si) {
    // After the file's nodes: an input is named like a node, so the two must differ.
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    for (const auto& d : scope.inputs) {
        const std::string id = scope.prefix + d.name;
        if (const auto it = m_index.find(id); it != m_index.end()) {
            error(d.loc, nullptr, "",
                  "input '" + d.name + "' has the id of node '" + d.name +
                      "' (connections name inputs as they name nodes, so the two must differ)");
            continue;
        }
        PendingNode n;
        if (auto given = scope.given_inputs.find(d.name); given != scope.given_inputs.end()) {
            n = std::move(given->second);
        } else if (d.default_value.is_string()) {
            const std::string& w = d.default_value.string;
            n.connections.push_back({"default", w.find('/') != std::string::npos ? "/" + w : scope.prefix + w,
                                     d.default_value.loc,
                                     d.type == ValueType::Color ? InputType::Color : InputType::Float, w});
            n.args.m_inputs["default"] = InputRef{};
        } else {
            InputRef in;
            in.type = d.default_value.is_number() ? ValueType::Float : ValueType::Color;
            for (int c = 0; c < 3; ++c)
                in.constant[c] = static_cast<float>(
                    d.default_value.is_number() ? d.default_value.number : d.default_value.items[c].number);
            n.args.m_inputs[d.name] = in;
        }
        n.id = id;
        n.display_id = d.name;
        n.file = scope.file;
        n.scope = si;
        n.loc = d.loc;
        n.type = &graph_input_type(d.type);
        n.type_name.clear();
        n.graph_input = true;
        n.args.node_id = id;
        n.args.tileable = m_tileable;
        // Like a parameter no field uses, an input nothing reads is probably a slip.
        bool read = false;
        for (const auto& other : m_nodes)
            for (const auto& c : other.connections) read = read || (c.target == id && c.via.empty());
        if (const auto* outputs = scope.root->find("outputs"); outputs && outputs->value.is_object())
            for (const auto& o : outputs->value.members) {
                const JsonValue* node =
                    o.value.is_object() && o.value.find("node") ? &o.value.find("node")->value : &o.value;
                read = read || (node->is_string() && node->string == d.name);
            }
        for (const auto& e : scope.inputs)
            read = read || (e.default_value.is_string() && e.default_value.string == d.name);
        if (!read)
            error(d.loc, nullptr, "", "input '" + d.name + "' is not used by any node or output",
                  Severity::Warning);
        m_index[id] = static_cast<int>(m_nodes.size());
        scope.names.push_back(d.name);
        ++m_node_count;
        m_nodes.push_back(std::move(n));
    }
}

PendingNode Compiler::as_written(const PendingNode& n, const PendingNode::Connection& c) const {
    PendingNode shown;
    if (c.via.empty()) {
        shown.id = n.id;
        shown.display_id = n.display_id;
        shown.file = n.file;
        shown.type = n.type;
        shown.type_name = n.type_name;
    } else {
        shown.id = shown.display_id = c.via;
        shown.file = m_scopes[static_cast<size_t>(c.scope)]->file;
        shown.type_name = "graph";
    }
    return shown;
}

void Compiler::apply_overrides() {
    Scope& scope = *m_scopes[0];
    std::set<std::string> given;
    std::vector<std::string> names;
    for (const auto& p : scope.params) names.push_back(p.name);
    for (const auto& o : m_options.overrides) {
        const std::string value = o.value.size() > 64 ? o.value.substr(0, 64) + "..." : o.value;
        const std::string what = m_options.overrides_origin + " " + o.name + "=" + value + ": ";
        if (!given.insert(o.name).second) {
            error({}, nullptr, "", what + "'" + o.name + "' is set more than once");
            continue;
        }
        if (o.name == "seed") {
            JsonError err;
            const auto v = parse_json(o.value, err, 1);
            if (!v || !v->is_number() || v->number != std::floor(v->number) || v->number < 0 ||
                v->number > static_cast<double>(kMaxSeed))
                error({}, nullptr, "",
                      what + "the graph seed must be an integer in [0, " + std::to_string(kMaxSeed) +
                          "], got '" + value + "'");
            else
                scope.seed = static_cast<uint64_t>(v->number);
            continue;
        }
        const ParamDecl* decl = scope.param(o.name);
        if (!decl) {
            if (scope.bad_params.count(o.name)) continue;  // its declaration's error is reported
            std::string list;
            for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
            error({}, nullptr, "",
                  what + "the graph has no parameter '" + o.name + "'" + suggest(o.name, names) +
                      (names.empty() ? "; it declares none (seed=N sets the graph seed)"
                                     : "; it has " + list + " (and seed=N sets the graph seed)"));
            continue;
        }
        std::string why;
        auto v = parse_parameter_text(*decl, o.value, why);
        if (!v) {
            error({}, nullptr, "", what + "parameter '" + o.name + "' " + why);
            continue;
        }
        scope.values[o.name] = {std::move(*v), "set by " + m_options.overrides_origin};
    }
}

void Compiler::read_nodes(int si) {
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    const JsonValue& root = *scope.root;
    const auto* nodes = root.find("nodes");
    if (!nodes) {
        error(root.loc, nullptr, "", "missing \"nodes\"");
    } else if (!nodes->value.is_object()) {
        error(nodes->value.loc, nullptr, "",
              "\"nodes\" must be an object of node id -> node, got " + nodes->value.describe());
    } else {
        if (static_cast<int>(nodes->value.members.size()) > m_options.max_nodes)
            error(nodes->value.loc, nullptr, "",
                  "too many nodes: " + std::to_string(nodes->value.members.size()) + " (at most " +
                      std::to_string(m_options.max_nodes) + ")");
        else
            for (const auto& m : nodes->value.members) {
                m_scope = si;
                read_node(m, si);
            }
    }
    m_scope = si;
    add_inputs(si);
    for (const auto& p : scope.params)
        if (!scope.used.count(p.name))
            error(p.loc, nullptr, "", "parameter '" + p.name + "' is not used by any field",
                  Severity::Warning);
}

void Compiler::read_node(const JsonValue::Member& m, int si) {
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    ++m_node_count;
    PendingNode n;
    n.id = scope.prefix + m.key;
    n.display_id = m.key;
    n.file = scope.file;
    n.scope = si;
    n.loc = m.key_loc;
    n.args.node_id = n.id;
    n.args.tileable = m_tileable;
    n.args.base_dir = scope.dir;
    scope.names.push_back(m.key);
    m_index[n.id] = static_cast<int>(m_nodes.size());
    if (!valid_name(m.key)) {
        error(m.key_loc, nullptr, "",
              "invalid node id \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
        n.ok = false;
    }
    const JsonValue& v = m.value;
    if (!v.is_object()) {
        error(v.loc, &n, "", "must be an object with a \"type\", got " + v.describe());
        n.ok = false;
        m_nodes.push_back(std::move(n));
        return;
    }
    const auto* type = v.find("type");
    if (!type) {
        error(v.loc, &n, "", "has no \"type\"");
        n.ok = false;
    } else if (!type->value.is_string()) {
        error(type->value.loc, &n, "", "\"type\" must be a string, got " + type->value.describe());
        n.ok = false;
    } else if (type->value.string == "graph") {
        read_instance(m, n);
        return;
    } else if (!(n.type = m_registry.find(type->value.string))) {
        std::vector<std::string> names = {"graph"};
        for (const auto* t : m_registry.all()) names.push_back(t->name);
        error(type->value.loc, &n, "",
              "unknown node type '" + type->value.string + "'" + suggest(type->value.string, names));
        n.ok = false;
    }
    if (!n.type) {
        m_nodes.push_back(std::move(n));
        return;
    }
    std::set<std::string> seen;
    for (const auto& f : v.members) {
        if (f.key == "type") continue;
        const FieldSpec* spec = n.type->field(f.key);
        if (!spec) {
            std::vector<std::string> names;
            for (const auto& fs : n.type->fields) names.push_back(fs.name);
            error(f.key_loc, &n, f.key, "is not a field of '" + n.type->name + "'" + suggest(f.key, names));
            n.ok = false;
            continue;
        }
        seen.insert(f.key);
        n.field_locs[f.key] = f.value.loc;
        // "$name" anywhere in the value: read the field as if the parameter's value stood there.
        JsonValue substituted;
        const JsonValue* value = &f.value;
        if (has_parameter_syntax(f.value)) {
            if (!substitute(n, *spec, f.value, substituted, true)) {
                n.ok = false;
                m_refs.clear();
                continue;
            }
            value = &substituted;
        }
        read_field(n, *spec, *value);
        m_refs.clear();
    }
    // Connections name nodes of the node's own file.
    for (auto& c : n.connections) {
        c.written = c.target;
        // '/' is in no id: "rock/base" names no node, not a sub-graph's inside.
        c.target = c.written.find('/') != std::string::npos ? "/" + c.written : scope.prefix + c.written;
    }
    for (const auto& spec : n.type->fields) {
        if (seen.count(spec.name)) continue;
        if (spec.required) {
            error(v.loc, &n, spec.name,
                  spec.kind == FieldKind::Input ? "is required (connect a node or give a constant)"
                                                : "is required");
            n.ok = false;
            continue;
        }
        set_default(n, spec);
    }
    // With a graph seed, a node's seed is derived from it, the node's id and its own seed.
    const FieldSpec* seed = n.type->field("seed");
    const auto own = n.args.m_numbers.find("seed");
    if (scope.seed && seed && seed->kind == FieldKind::Integer && own != n.args.m_numbers.end()) {
        const double d = derive_seed(*scope.seed, n.display_id, static_cast<uint64_t>(own->second[0]));
        own->second = {d, d, d};
    }
    m_nodes.push_back(std::move(n));
}

namespace {

void set_locations(JsonValue& v, SourceLoc loc) {
    v.loc = loc;
    for (auto& item : v.items) set_locations(item, loc);
}

std::string with_article(ParamType t) {
    return (t == ParamType::Integer || t == ParamType::Enum ? "an " : "a ") + std::string(param_type_name(t));
}

std::string loc_text(const std::string& file, SourceLoc loc) {
    return file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
}

/// The field a sub-graph node's field is, for its parameter `p`.
FieldSpec field_for_parameter(const ParamDecl& p) {
    switch (p.type) {
        case ParamType::Float:
            return number_field(p.name, 0, p.min, p.max, p.description);
        case ParamType::Integer: {
            FieldSpec f = number_field(p.name, 0, p.min, p.max, p.description);
            f.kind = FieldKind::Integer;
            return f;
        }
        case ParamType::Bool:
            return bool_field(p.name, false, p.description);
        case ParamType::Color:
            return color_input_field(p.name, {0, 0, 0}, p.description);
        case ParamType::Enum:
            return enum_field(p.name, "", p.values, p.description);
        case ParamType::String:
            return string_field(p.name, p.description);
    }
    return number_field(p.name, 0, p.min, p.max, p.description);
}

}  // namespace

bool Compiler::substitute(PendingNode& n, const FieldSpec& spec, const JsonValue& v, JsonValue& out,
                          bool whole) {
    if (v.is_array()) {
        out = v;
        for (size_t i = 0; i < v.items.size(); ++i)
            if (!substitute(n, spec, v.items[i], out.items[i], false)) return false;
        return true;
    }
    out = v;
    if (!v.is_string() || v.string.empty() || v.string[0] != '$') return true;
    const auto ref = parameter_reference(v.string);
    if (!ref) {  // "$$..." stands for "$..."
        out.string.erase(0, 1);
        return true;
    }
    const std::string name(*ref);
    Scope& scope = *m_scopes[static_cast<size_t>(n.scope)];
    const ParamDecl* p = scope.param(name);
    if (!p) {
        if (scope.bad_params.count(name)) return false;  // its declaration's error is reported
        std::vector<std::string> names;
        for (const auto& d : scope.params) names.push_back(d.name);
        error(v.loc, &n, spec.name,
              "refers to unknown parameter '" + name + "'" +
                  (names.empty() ? " (the graph declares no \"parameters\")" : suggest(name, names)));
        return false;
    }
    scope.used.insert(name);
    const std::string declared =
        " (declared at " + loc_text(scope.file.empty() ? m_file.path : scope.file, p->loc) + ")";
    if (whole && !parameter_fits_field(p->type, spec)) {
        error(v.loc, &n, spec.name,
              "takes " + field_parameter_types(spec) + ", but parameter '" + name + "' is " +
                  with_article(p->type) + declared);
        return false;
    }
    if (!whole && p->type != ParamType::Float && p->type != ParamType::Integer &&
        p->type != ParamType::Color) {
        error(v.loc, &n, spec.name,
              "cannot take parameter '" + name + "', " + with_article(p->type) +
                  ", inside an array: only float, integer and color parameters can" + declared);
        return false;
    }
    const Scope::Bound& b = scope.values.at(name);
    out = b.value;
    set_locations(out, v.loc);
    m_refs.push_back({v.loc, " (parameter '" + name + "' is " + json_text(b.value) + ", " + b.origin + ")"});
    return true;
}

void Compiler::read_instance(const JsonValue::Member& m, PendingNode& n) {
    namespace fs = std::filesystem;
    const int parent_index = n.scope;
    n.type_name = "graph";
    auto fail = [&] {
        n.ok = false;
        m_index[n.id] = static_cast<int>(m_nodes.size());
        m_nodes.push_back(std::move(n));
    };
    const JsonValue& v = m.value;
    const auto* path_member = v.find("path");
    if (!path_member) {
        error(v.loc, &n, "path", "is required (the sub-graph's file, relative to this file)");
        return fail();
    }
    n.field_locs["path"] = path_member->value.loc;
    JsonValue substituted;
    if (has_parameter_syntax(path_member->value) &&
        !substitute(n, string_field("path", ""), path_member->value, substituted, true)) {
        m_refs.clear();
        return fail();
    }
    const JsonValue& path = has_parameter_syntax(path_member->value) ? substituted : path_member->value;
    if (!path.is_string() || path.string.empty()) {
        error(path.loc, &n, "path",
              "must be the sub-graph's file (a non-empty string), got " + path.describe());
        m_refs.clear();
        return fail();
    }
    m_refs.clear();
    const SourceLoc path_loc = path.loc;
    const Scope& parent = *m_scopes[static_cast<size_t>(parent_index)];
    const fs::path full = fs::path(parent.dir) / path.string;
    const std::string shown = full.lexically_normal().string();
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(full, ec);
    if (ec) canonical = fs::absolute(full, ec).lexically_normal();
    auto chain_text = [&] {
        std::string t;
        for (const auto& c : parent.chain_names) t += c + " -> ";
        return t + shown;
    };
    if (std::find(parent.chain.begin(), parent.chain.end(), canonical.string()) != parent.chain.end()) {
        error(path_loc, &n, "path", "makes a cycle of sub-graphs: " + chain_text());
        return fail();
    }
    if (static_cast<int>(parent.chain.size()) > m_options.max_subgraph_depth) {
        error(path_loc, &n, "path",
              "nests sub-graphs more than " + std::to_string(m_options.max_subgraph_depth) +
                  " deep: " + chain_text());
        return fail();
    }
    auto& cached = m_subfiles[canonical.string()];
    if (!cached) {
        cached = std::make_unique<SubFile>();
        cached->root = read_graph_file(full.string(), cached->error);
    }
    if (!cached->root) {
        error(path_loc, &n, "path", "cannot load sub-graph " + shown + ": " + cached->error);
        return fail();
    }
    const JsonValue& root = *cached->root;
    if (!root.is_object()) {
        error(path_loc, &n, "path",
              "cannot load sub-graph " + shown + ": a graph file must be a JSON object, got " +
                  root.describe());
        return fail();
    }
    if (const auto* nodes = root.find("nodes"); nodes && nodes->value.is_object()) {
        const size_t count = nodes->value.members.size();
        if (static_cast<size_t>(m_node_count) + count > static_cast<size_t>(m_options.max_nodes)) {
            error(path_loc, &n, "path",
                  "brings the graph to more than " + std::to_string(m_options.max_nodes) +
                      " nodes with the sub-graphs' nodes (sub-graph " + shown + " has " +
                      std::to_string(count) + ")");
            return fail();
        }
    }

    auto sub = std::make_unique<Scope>();
    sub->root = &root;
    sub->file = shown;
    sub->dir = full.parent_path().string();
    sub->prefix = parent.prefix + m.key + "/";
    sub->chain = parent.chain;
    sub->chain.push_back(canonical.string());
    sub->chain_names = parent.chain_names;
    sub->chain_names.push_back(shown);
    const int si = static_cast<int>(m_scopes.size());
    m_scopes.push_back(std::move(sub));
    Scope& scope = *m_scopes.back();
    // Errors in the sub-graph's file (not in this node's fields) also fail this node.
    size_t before = m_scope_errors;
    m_scope = si;
    read_header(si);
    m_scope = parent_index;
    size_t sub_errors = m_scope_errors - before;

    // The node's fields: "path", "seed" and the sub-graph's parameters.
    bool ok = true;
    std::optional<uint64_t> own_seed;
    std::vector<std::string> field_names = {"type", "path", "seed"};
    for (const auto& p : scope.params) field_names.push_back(p.name);
    for (const auto& d : scope.inputs) field_names.push_back(d.name);
    const std::string set_here = "set by node '" + n.display_id + "' at ";
    for (const auto& f : v.members) {
        if (f.key == "type" || f.key == "path") continue;
        const ParamDecl* p = scope.param(f.key);
        const InputDecl* input = p ? nullptr : scope.input(f.key);
        const FieldSpec spec = f.key == "seed" ? seed_field()
                               : p             ? field_for_parameter(*p)
                               : input         ? field_for_input(*input)
                                               : FieldSpec{};
        if (f.key != "seed" && !p && !input) {
            if (!scope.bad_params.count(f.key) && !scope.bad_inputs.count(f.key))
                error(f.key_loc, &n, f.key,
                      "is not a parameter or an input of sub-graph " + shown + suggest(f.key, field_names));
            ok = false;
            continue;
        }
        n.field_locs[f.key] = f.value.loc;
        JsonValue substituted;
        if (has_parameter_syntax(f.value) && !substitute(n, spec, f.value, substituted, true)) {
            m_refs.clear();
            ok = false;
            continue;
        }
        const JsonValue& value = has_parameter_syntax(f.value) ? substituted : f.value;
        if (input) {
            // Read as the field of a node in this file: a node id connects it (resolved here,
            // as this node's connections are), a constant sets it.
            PendingNode given;
            given.id = n.id;
            given.display_id = n.display_id;
            given.file = n.file;
            given.scope = parent_index;
            given.loc = n.loc;
            given.type_name = "graph";
            read_field(given, spec, value);
            for (auto& c : given.connections) {
                c.written = c.target;
                c.target =
                    c.written.find('/') != std::string::npos ? "/" + c.written : parent.prefix + c.written;
                c.scope = parent_index;
                c.via = n.display_id;
            }
            if (given.ok)
                scope.given_inputs[f.key] = std::move(given);
            else
                ok = false;  // reported; the node fails, and the input keeps its default meanwhile
        } else if (f.key == "seed") {
            if (!value.is_number() || value.number != std::floor(value.number) || value.number < 0 ||
                value.number > static_cast<double>(kMaxSeed)) {
                error(value.loc, &n, "seed",
                      "must be an integer in [0, " + std::to_string(kMaxSeed) + "], got " + json_text(value));
                ok = false;
            } else {
                own_seed = static_cast<uint64_t>(value.number);
            }
        } else if (const std::string why = check_parameter_value(*p, value); !why.empty()) {
            error(value.loc, &n, f.key, why);
            ok = false;
        } else {
            scope.values[f.key] = {value,
                                   set_here + loc_text(n.file.empty() ? m_file.path : n.file, f.value.loc)};
        }
        m_refs.clear();
    }
    // Two nodes using one sub-graph differ unless given the same seed: without one, the
    // node's id picks the sub-graph's seed.
    const uint64_t parent_seed = parent.seed.value_or(0);
    scope.seed = own_seed ? derive_seed(parent_seed, "", *own_seed) : derive_seed(parent_seed, m.key, 0);

    Instance inst;
    inst.id = n.id;
    inst.loc = n.loc;
    inst.scope = parent_index;
    inst.first = m_nodes.size();
    before = m_scope_errors;
    read_nodes(si);
    m_scope = si;
    const auto outputs = read_subgraph_outputs(si);
    m_scope = parent_index;
    inst.end = m_nodes.size();
    sub_errors += m_scope_errors - before;
    if (sub_errors > 0) {
        error(path_loc, &n, "path", "sub-graph " + shown + " has errors (reported with its file name)");
        ok = false;
    }
    if (!ok || outputs.empty()) return fail();
    // The node's outputs: "rock" is its first, "rock:NAME" each by name.
    Scope& parent_scope = *m_scopes[static_cast<size_t>(parent_index)];
    m_index[n.id] = m_index.at(scope.prefix + outputs.front().second);
    for (const auto& [name, node] : outputs) {
        m_index[n.id + ":" + name] = m_index.at(scope.prefix + node);
        parent_scope.names.push_back(m.key + ":" + name);
        inst.outputs.push_back(name);
    }
    m_instances.push_back(std::move(inst));
    m_program->m_input_files.push_back({shown, n.id});
}

std::vector<std::pair<std::string, std::string>> Compiler::read_subgraph_outputs(int si) {
    // Only which node each output is: colour spaces and the like apply to baked files.
    const Scope& scope = *m_scopes[static_cast<size_t>(si)];
    const JsonValue& root = *scope.root;
    std::vector<std::pair<std::string, std::string>> out;
    const auto* outputs = root.find("outputs");
    if (!outputs) {
        error(root.loc, nullptr, "", "missing \"outputs\" (a sub-graph's outputs are its node's outputs)");
        return out;
    }
    const JsonValue& o = outputs->value;
    if (!o.is_object() || o.members.empty()) {
        error(o.loc, nullptr, "",
              "\"outputs\" must be a non-empty object of output name -> node, got " +
                  (o.is_object() ? "an empty object" : o.describe()));
        return out;
    }
    for (const auto& m : o.members) {
        const JsonValue* node = &m.value;
        if (m.value.is_object()) {
            const auto* f = m.value.find("node");
            node = f ? &f->value : nullptr;
        }
        if (!valid_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "invalid output name \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
        } else if (!node || !node->is_string()) {
            error((node ? *node : m.value).loc, nullptr, "",
                  "output '" + m.key + "' must be a node id or {\"node\": id, ...}, got " +
                      (node ? *node : m.value).describe());
        } else if (node->string.find('/') != std::string::npos ||
                   !m_index.count(scope.prefix + node->string)) {
            error(node->loc, nullptr, "",
                  "output '" + m.key + "' refers to unknown node '" + node->string + "'" +
                      suggest(node->string, scope.names));
        } else {
            out.emplace_back(m.key, node->string);
        }
    }
    return out;
}

void Compiler::set_default(PendingNode& n, const FieldSpec& spec) {
    switch (spec.kind) {
        case FieldKind::Input: {
            InputRef in;
            in.type = spec.default_channels == 3 ? ValueType::Color : ValueType::Float;
            for (int c = 0; c < 3; ++c) in.constant[c] = static_cast<float>(spec.default_value[c]);
            n.args.m_inputs[spec.name] = in;
            break;
        }
        case FieldKind::Enum:
        case FieldKind::String:
            n.args.m_choices[spec.name] = spec.default_choice;
            break;
        case FieldKind::Stops:
            n.args.m_stops[spec.name] = spec.default_stops;
            break;
        default:
            n.args.m_numbers[spec.name] = spec.default_value;
            break;
    }
}

void Compiler::read_field(PendingNode& n, const FieldSpec& spec, const JsonValue& v) {
    auto bad = [&](const std::string& msg) {
        error(v.loc, &n, spec.name, msg);
        n.ok = false;
    };
    auto in_range = [&](double x) { return x >= spec.min && x <= spec.max; };
    switch (spec.kind) {
        case FieldKind::Input: {
            InputRef in;
            if (v.is_string()) {
                n.connections.push_back({spec.name, v.string, v.loc, spec.input_type});
                in.node = 0;  // resolved later
                n.args.m_inputs[spec.name] = in;
                return;
            }
            if (v.is_number()) {
                in.type = ValueType::Float;
                in.constant = {static_cast<float>(v.number), static_cast<float>(v.number),
                               static_cast<float>(v.number)};
            } else if (v.is_array() && v.items.size() == 3 &&
                       std::all_of(v.items.begin(), v.items.end(),
                                   [](const JsonValue& i) { return i.is_number(); })) {
                if (spec.input_type == InputType::Float)
                    return bad("expects a float (a number or a node id), got a colour [r, g, b]");
                in.type = ValueType::Color;
                for (int c = 0; c < 3; ++c) in.constant[c] = static_cast<float>(v.items[c].number);
            } else {
                const char* what = spec.input_type == InputType::Float ? "a number" : "a number, [r, g, b]";
                return bad(std::string("must be ") + what + " or the id of a node, got " + v.describe());
            }
            // Constants are evaluated in float: a larger magnitude would silently become infinity.
            for (int c = 0; c < 3; ++c) {
                if (std::isfinite(in.constant[c])) continue;
                const JsonValue& x = v.is_number() ? v : v.items[c];
                error(x.loc, &n, spec.name,
                      "must be within the float range (magnitude at most 3.4e+38), got " +
                          format_field_number(x.number));
                n.ok = false;
                return;
            }
            n.args.m_inputs[spec.name] = in;
            return;
        }
        case FieldKind::Number:
        case FieldKind::Integer: {
            const bool integer = spec.kind == FieldKind::Integer;
            const std::string what = integer ? "an integer" : "a number";
            if (v.is_string())
                return bad("must be " + what + range_text(spec) +
                           " (it is a parameter, not an input: it cannot be connected to a node), got " +
                           v.describe());
            if (!v.is_number() || (integer && v.number != std::floor(v.number)) || !in_range(v.number))
                return bad("must be " + what + range_text(spec) + ", got " + v.describe());
            n.args.m_numbers[spec.name] = {v.number, v.number, v.number};
            return;
        }
        case FieldKind::Bool:
            if (!v.is_bool()) return bad("must be true or false, got " + v.describe());
            n.args.m_numbers[spec.name] = {v.boolean ? 1.0 : 0.0, 0, 0};
            return;
        case FieldKind::Enum: {
            if (!v.is_string() ||
                std::find(spec.choices.begin(), spec.choices.end(), v.string) == spec.choices.end()) {
                std::string list;
                for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
                return bad("must be one of " + list + ", got " + v.describe() +
                           (v.is_string() ? suggest(v.string, spec.choices) : ""));
            }
            n.args.m_choices[spec.name] = v.string;
            return;
        }
        case FieldKind::Vector: {
            std::array<double, 3> a{};
            if (v.is_number()) {
                a = {v.number, v.number, v.number};
            } else if (v.is_array() && v.items.size() == 3) {
                // A bad component is reported where it stands, not as "got an array".
                for (int c = 0; c < 3; ++c) {
                    const JsonValue& item = v.items[c];
                    if (!item.is_number() || !in_range(item.number)) {
                        error(item.loc, &n, spec.name,
                              std::string("component ") + "xyz"[c] + " must be a number" + range_text(spec) +
                                  ", got " +
                                  (item.is_number() ? format_field_number(item.number) : item.describe()));
                        n.ok = false;
                        return;
                    }
                    a[c] = item.number;
                }
            } else {
                return bad("must be a number or [x, y, z]" + range_text(spec) + ", got " +
                           (v.is_array() ? "an array of " + std::to_string(v.items.size()) + " elements"
                                         : v.describe()));
            }
            for (double x : a)
                if (!in_range(x))
                    return bad("must have components" + range_text(spec) + ", got " + format_field_number(x));
            n.args.m_numbers[spec.name] = a;
            return;
        }
        case FieldKind::Stops: {
            if (v.is_array() && v.items.size() > 256)
                return bad("may have at most 256 stops, got " + std::to_string(v.items.size()));
            if (!v.is_array() || v.items.empty())
                return bad("must be a non-empty array of [position, value or [r, g, b]], got " +
                           (v.is_array() ? "an empty array" : v.describe()));
            std::vector<RampStop> stops;
            for (const auto& item : v.items) {
                RampStop s;
                const bool shape = item.is_array() && item.items.size() == 2 && item.items[0].is_number();
                bool value_ok = false;
                if (shape) {
                    const JsonValue& c = item.items[1];
                    if (c.is_number()) {
                        s.color = {static_cast<float>(c.number), static_cast<float>(c.number),
                                   static_cast<float>(c.number)};
                        value_ok = true;
                    } else if (c.is_array() && c.items.size() == 3 &&
                               std::all_of(c.items.begin(), c.items.end(),
                                           [](const JsonValue& i) { return i.is_number(); })) {
                        for (int k = 0; k < 3; ++k) s.color[k] = static_cast<float>(c.items[k].number);
                        value_ok = true;
                    }
                }
                if (!value_ok) {
                    error(item.loc, &n, spec.name,
                          "each stop must be [position, value or [r, g, b]], got " + item.describe());
                    n.ok = false;
                    return;
                }
                if (!std::all_of(s.color.begin(), s.color.end(), [](float x) { return std::isfinite(x); })) {
                    error(item.items[1].loc, &n, spec.name,
                          "stop values must be within the float range (magnitude at most 3.4e+38)");
                    n.ok = false;
                    return;
                }
                const double pos = item.items[0].number;
                if (pos < 0.0 || pos > 1.0) {
                    error(item.items[0].loc, &n, spec.name,
                          "stop positions must be in [0, 1], got " + format_field_number(pos));
                    n.ok = false;
                    return;
                }
                s.position = static_cast<float>(pos);
                stops.push_back(s);
            }
            std::stable_sort(stops.begin(), stops.end(),
                             [](const RampStop& a, const RampStop& b) { return a.position < b.position; });
            n.args.m_stops[spec.name] = std::move(stops);
            return;
        }
        case FieldKind::String:
            if (!v.is_string()) return bad("must be a string, got " + v.describe());
            if (v.string.empty()) return bad("must not be empty");
            n.args.m_choices[spec.name] = v.string;
            return;
    }
}

bool Compiler::resolve_connections() {
    bool ok = true;
    for (auto& n : m_nodes) {
        for (const auto& c : n.connections) {
            if (m_index.count(c.target)) continue;
            n.ok = false;
            ok = false;
            const Scope& scope = *m_scopes[static_cast<size_t>(c.scope >= 0 ? c.scope : n.scope)];
            const PendingNode shown = as_written(n, c);
            // "rock:albedo": an output of sub-graph node 'rock'.
            const size_t colon = c.written.find(':');
            const auto base = colon == std::string::npos
                                  ? m_index.end()
                                  : m_index.find(scope.prefix + c.written.substr(0, colon));
            if (base != m_index.end()) {
                const std::string id = scope.prefix + c.written.substr(0, colon);
                const auto inst = std::find_if(m_instances.begin(), m_instances.end(),
                                               [&](const Instance& i) { return i.id == id; });
                const std::string output = c.written.substr(colon + 1);
                if (inst != m_instances.end()) {
                    std::string list;
                    for (const auto& o : inst->outputs) list += (list.empty() ? "" : ", ") + o;
                    error(c.loc, &shown, c.field,
                          "refers to output '" + output + "' of node '" + c.written.substr(0, colon) +
                              "', whose sub-graph has no such output" + suggest(output, inst->outputs) +
                              " (it has: " + list + ")");
                } else if (m_nodes[static_cast<size_t>(base->second)].type &&
                           m_nodes[static_cast<size_t>(base->second)].display_id ==
                               c.written.substr(0, colon)) {
                    error(c.loc, &shown, c.field,
                          "refers to '" + c.written + "', but node '" + c.written.substr(0, colon) +
                              "' is not a sub-graph (only nodes of type graph have named outputs)");
                }
                continue;  // else a sub-graph node that failed: already reported
            }
            error(c.loc, &shown, c.field,
                  "refers to unknown node '" + c.written + "'" + suggest(c.written, scope.names));
        }
    }
    return ok;
}

std::vector<int> Compiler::topological_order() {
    // Depth-first; a back edge is a cycle, reported once with its path. The nodes on a cycle
    // then never get typed (one of their inputs is always untyped), so the order is still
    // used to type and check the rest of the graph: its errors are reported too.
    enum Mark { White, Grey, Black };
    std::vector<Mark> mark(m_nodes.size(), White);
    std::vector<int> order, stack_nodes;
    std::vector<int> depth(m_nodes.size(), 0);
    std::function<void(int)> visit = [&](int i) {
        mark[i] = Grey;
        stack_nodes.push_back(i);
        for (const auto& c : m_nodes[i].connections) {
            const auto it = m_index.find(c.target);
            if (it == m_index.end()) continue;
            const int j = it->second;
            if (mark[j] == Grey) {
                // The cycle, each node consuming the next and the last the first. It is reported
                // at the connection written in the outermost file (a cycle through a sub-graph's
                // input is the including graph's doing), else at the one that closed it.
                const auto from = std::find(stack_nodes.begin(), stack_nodes.end(), j);
                const std::vector<int> cycle(from, stack_nodes.end());
                auto depth = [&](const PendingNode& u, const PendingNode::Connection& e) {
                    return m_scopes[static_cast<size_t>(e.scope >= 0 ? e.scope : u.scope)]->chain.size();
                };
                size_t at = cycle.size() - 1;
                const PendingNode::Connection* edge = &c;
                for (size_t k = 0; k + 1 < cycle.size(); ++k) {
                    const PendingNode& u = m_nodes[cycle[k]];
                    for (const auto& e : u.connections) {
                        const auto t = m_index.find(e.target);
                        if (t == m_index.end() || t->second != cycle[k + 1]) continue;
                        if (depth(u, e) < depth(m_nodes[cycle[at]], *edge)) {
                            at = k;
                            edge = &e;
                        }
                        break;
                    }
                }
                std::string path;
                for (size_t k = 0; k <= cycle.size(); ++k)
                    path += (k ? " -> " : "") + m_nodes[cycle[(at + 1 + k) % cycle.size()]].id;
                PendingNode& u = m_nodes[cycle[at]];
                const PendingNode shown = as_written(u, *edge);
                error(edge->loc, &shown, edge->field, "makes a cycle: " + path);
                u.ok = false;
            } else if (mark[j] == White) {
                visit(j);  // at most max_nodes deep
            }
        }
        stack_nodes.pop_back();
        mark[i] = Black;
        order.push_back(i);
    };
    for (size_t i = 0; i < m_nodes.size(); ++i)
        if (mark[i] == White) visit(static_cast<int>(i));

    // Evaluation recurses along connections: bound the longest chain. Producers come first
    // in `order`, so each node's inputs have their chain length already.
    std::vector<int> chain(m_nodes.size(), 0);
    for (int i : order) {
        int longest = 0;
        for (const auto& c : m_nodes[i].connections) {
            const auto it = m_index.find(c.target);
            if (it != m_index.end()) longest = std::max(longest, chain[it->second]);
        }
        chain[i] = longest + 1;
        if (chain[i] == m_options.max_depth + 1)
            error(m_nodes[i].loc, &m_nodes[i], "",
                  "ends a chain of more than " + std::to_string(m_options.max_depth) + " connected nodes");
        if (chain[i] > m_options.max_depth) m_nodes[i].ok = false;
    }
    return order;
}

void Compiler::infer_types(const std::vector<int>& order) {
    for (int i : order) {
        PendingNode& n = m_nodes[i];
        if (!n.type) continue;
        bool inputs_typed = true;
        for (auto& c : n.connections) {
            // A dangling connection is reported by resolve_connections; look it up without
            // inserting, or it would alias node 0 and hide an output naming the same id.
            const auto it = m_index.find(c.target);
            if (it == m_index.end()) {
                inputs_typed = false;
                continue;
            }
            const PendingNode& src = m_nodes[it->second];
            if (!src.typed) {
                inputs_typed = false;
                continue;
            }
            InputRef& in = n.args.m_inputs[c.field];
            in.type = src.output;
            if (c.expects == InputType::Float && src.output == ValueType::Color) {
                const PendingNode shown = as_written(n, c);
                error(c.loc, &shown, c.field,
                      "expects a float, but node '" + (c.written.empty() ? src.id : c.written) + "' (" +
                          src.type->name + ") gives a color; convert it with a 'luminance' node");
                n.ok = false;
            }
        }
        if (!inputs_typed || !n.ok) continue;
        if (n.type->output_type) {
            n.output = n.type->output_type(n.args);
        } else if (n.type->fixed_output == InputType::Any) {
            n.output = ValueType::Float;
            for (const auto& f : n.type->fields)
                if (f.kind == FieldKind::Input && f.input_type == InputType::Any &&
                    n.args.m_inputs[f.name].type == ValueType::Color)
                    n.output = ValueType::Color;
        } else {
            n.output = n.type->fixed_output == InputType::Color ? ValueType::Color : ValueType::Float;
        }
        n.typed = true;
    }
}

void Compiler::read_outputs(const JsonValue& root) {
    const auto* outputs = root.find("outputs");
    if (!outputs) {
        error(root.loc, nullptr, "", "missing \"outputs\" (which nodes to bake)");
        return;
    }
    const JsonValue& o = outputs->value;
    if (!o.is_object() || o.members.empty()) {
        error(o.loc, nullptr, "",
              "\"outputs\" must be a non-empty object of output name -> node, got " +
                  (o.is_object() ? "an empty object" : o.describe()));
        return;
    }
    // The file's own nodes, inputs and sub-graph outputs ("rock:height"), not the ids of
    // inlined sub-graph nodes ("rock/n"): those are the compiler's, not the file's.
    const std::vector<std::string>& ids = m_scopes[0]->names;
    for (const auto& m : o.members) {
        OutputSpec spec;
        spec.name = m.key;
        if (!valid_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "invalid output name \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
            continue;
        }
        const JsonValue* node = nullptr;
        if (m.value.is_string()) {
            node = &m.value;
        } else if (m.value.is_object()) {
            for (const auto& f : m.value.members) {
                if (f.key == "node") {
                    node = &f.value;
                } else if (f.key == "color_space") {
                    if (f.value.is_string() && f.value.string == "srgb")
                        spec.color_space = ColorSpace::Srgb;
                    else if (f.value.is_string() && f.value.string == "linear")
                        spec.color_space = ColorSpace::Linear;
                    else
                        error(f.value.loc, nullptr, "",
                              "output '" + m.key + "': \"color_space\" must be \"srgb\" or \"linear\", got " +
                                  f.value.describe());
                } else if (f.key == "bit_depth") {
                    const JsonValue& d = f.value;
                    if (d.is_number() && (d.number == 8 || d.number == 16))
                        spec.bit_depth = d.number == 8 ? "8" : "16";
                    else if (d.is_string() && (d.string == "half" || d.string == "float"))
                        spec.bit_depth = d.string;
                    else
                        error(d.loc, nullptr, "",
                              "output '" + m.key +
                                  "': \"bit_depth\" must be 8, 16, \"half\" or \"float\", got " +
                                  d.describe());
                } else if (f.key == "normal_convention") {
                    if (f.value.is_string() && f.value.string == "opengl")
                        spec.normal_convention = NormalConvention::OpenGl;
                    else if (f.value.is_string() && f.value.string == "directx")
                        spec.normal_convention = NormalConvention::DirectX;
                    else
                        error(f.value.loc, nullptr, "",
                              "output '" + m.key +
                                  "': \"normal_convention\" must be \"opengl\" or \"directx\", got " +
                                  f.value.describe());
                } else {
                    error(f.key_loc, nullptr, "",
                          "output '" + m.key + "': unknown key \"" + f.key + "\"" +
                              suggest(f.key, {"node", "color_space", "bit_depth", "normal_convention"}));
                }
            }
            if (!node) {
                error(m.value.loc, nullptr, "", "output '" + m.key + "' has no \"node\"");
                continue;
            }
        } else {
            error(m.value.loc, nullptr, "",
                  "output '" + m.key + "' must be a node id or {\"node\": id, \"color_space\": ...}, got " +
                      m.value.describe());
            continue;
        }
        if (!node->is_string()) {
            error(node->loc, nullptr, "",
                  "output '" + m.key + "': \"node\" must be a node id, got " + node->describe());
            continue;
        }
        if (const size_t slash = node->string.find('/'); slash != std::string::npos) {
            // "rock/n": a node inside sub-graph node 'rock', which only the compiler names.
            const std::string base = node->string.substr(0, slash);
            const auto inst = std::find_if(m_instances.begin(), m_instances.end(),
                                           [&](const Instance& i) { return i.scope == 0 && i.id == base; });
            std::string list;
            if (inst != m_instances.end())
                for (const auto& name : inst->outputs)
                    list += (list.empty() ? "'" : ", '") + base + ":" + name + "'";
            error(node->loc, nullptr, "",
                  "output '" + m.key + "' refers to unknown node '" + node->string + "'" +
                      (list.empty() ? ""
                                    : ": the nodes of sub-graph node '" + base +
                                          "' are not the graph's; name one of its outputs (" + list + ")"));
            continue;
        }
        if (!m_index.count(node->string)) {
            error(node->loc, nullptr, "",
                  "output '" + m.key + "' refers to unknown node '" + node->string + "'" +
                      suggest(node->string, ids));
            continue;
        }
        spec.node = node->string;
        spec.loc = node->loc;
        if (const PendingNode& n = m_nodes[m_index[spec.node]];
            spec.normal_convention && n.typed && n.output != ValueType::Color) {
            error(m.value.find("normal_convention")->value.loc, nullptr, "",
                  "output '" + m.key + "': \"normal_convention\" is for normal maps, and node '" + n.id +
                      "' gives a float");
            continue;
        }
        m_output_specs.push_back(spec);
    }
}

void Compiler::read_pack(const JsonValue& root) {
    const auto* pack = root.find("pack");
    if (!pack) return;
    const JsonValue& p = pack->value;
    if (!p.is_object()) {
        error(p.loc, nullptr, "",
              "\"pack\" must be an object of image name -> channel map (e.g. {\"orm\": {\"r\": \"ao\", "
              "\"g\": \"roughness\", \"b\": \"metallic\"}}), got " +
                  p.describe());
        return;
    }
    constexpr size_t kMaxPacks = 64;  // each is a full-size image in memory
    if (p.members.size() > kMaxPacks) {
        error(p.loc, nullptr, "",
              "too many packed images: " + std::to_string(p.members.size()) + " (at most " +
                  std::to_string(kMaxPacks) + ")");
        return;
    }
    // The channel map itself in place of image name -> channel map: one error, with the fix.
    if (!p.members.empty() && std::all_of(p.members.begin(), p.members.end(), [](const JsonValue::Member& m) {
            return (m.key == "r" || m.key == "g" || m.key == "b" || m.key == "a") && !m.value.is_object();
        })) {
        error(
            p.loc, nullptr, "",
            "\"pack\" maps image names to channel maps: put the channels under the packed image's name, e.g. "
            "\"pack\": {\"orm\": {\"r\": \"ao\", \"g\": \"roughness\", \"b\": \"metallic\"}}");
        return;
    }
    for (const auto& m : p.members) {
        if (!valid_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "invalid packed image name \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
            continue;
        }
        if (std::any_of(m_output_specs.begin(), m_output_specs.end(),
                        [&](const OutputSpec& o) { return o.name == m.key; })) {
            error(m.key_loc, nullptr, "",
                  "pack '" + m.key +
                      "': an output has that name too (packed images and outputs share the "
                      "{output} file names)");
            continue;
        }
        if (!m.value.is_object() || m.value.members.empty()) {
            error(m.value.loc, nullptr, "",
                  "pack '" + m.key +
                      "' must be an object of channel (\"r\", \"g\", \"b\", \"a\") -> output " +
                      "or constant, got " + (m.value.is_object() ? "an empty object" : m.value.describe()));
            continue;
        }
        PackedImage img;
        img.name = m.key;
        img.loc = m.key_loc;
        img.channels.resize(m.value.find("a") ? 4 : 3);  // absent r, g, b channels hold 0
        bool ok = true;
        for (const auto& c : m.value.members) {
            static const std::vector<std::string> kChannels = {"r", "g", "b", "a"};
            const auto it = std::find(kChannels.begin(), kChannels.end(), c.key);
            if (it == kChannels.end()) {
                error(c.key_loc, nullptr, "",
                      "pack '" + m.key + "': unknown channel \"" + c.key +
                          "\" (use \"r\", \"g\", \"b\" or \"a\")");
                ok = false;
                continue;
            }
            ok = read_pack_channel(m.key, c, img.channels[static_cast<size_t>(it - kChannels.begin())]) && ok;
        }
        if (ok) m_packs.push_back(std::move(img));
    }
}

bool Compiler::read_pack_channel(const std::string& pack, const JsonValue::Member& m, PackChannel& ch) {
    const std::string where = "pack '" + pack + "': channel '" + m.key + "': ";
    const JsonValue& v = m.value;
    const JsonValue* output = nullptr;   // a string naming an output ("ao", "albedo.r")
    const JsonValue* channel = nullptr;  // {"channel": "r"}
    const JsonValue* value = nullptr;    // a constant
    if (v.is_string()) {
        output = &v;
    } else if (v.is_number()) {
        value = &v;
    } else if (v.is_object()) {
        for (const auto& f : v.members) {
            if (f.key == "output") {
                output = &f.value;
            } else if (f.key == "channel") {
                channel = &f.value;
            } else if (f.key == "value") {
                value = &f.value;
            } else if (f.key == "invert") {
                if (!f.value.is_bool()) {
                    error(f.value.loc, nullptr, "",
                          where + "\"invert\" must be true or false, got " + f.value.describe());
                    return false;
                }
                ch.invert = f.value.boolean;
            } else {
                error(f.key_loc, nullptr, "",
                      where + "unknown key \"" + f.key + "\"" +
                          suggest(f.key, {"output", "channel", "value", "invert"}));
                return false;
            }
        }
        if ((output != nullptr) == (value != nullptr)) {
            error(v.loc, nullptr, "",
                  where + (output ? "give \"output\" or \"value\", not both"
                                  : "needs \"output\" (an output's name) or \"value\" (a constant)"));
            return false;
        }
        if (channel && !output) {
            error(channel->loc, nullptr, "", where + "\"channel\" picks a channel of an \"output\"");
            return false;
        }
    } else {
        error(v.loc, nullptr, "",
              where +
                  "must be an output's name, a constant in [0, 1] or {\"output\": name, \"invert\": true}, "
                  "got " +
                  v.describe());
        return false;
    }
    if (value) {
        if (!value->is_number() || !std::isfinite(value->number) || value->number < 0 || value->number > 1) {
            error(value->loc, nullptr, "",
                  where + "a constant must be a number in [0, 1], got " + value->describe());
            return false;
        }
        ch.constant = static_cast<float>(value->number);
        return true;
    }
    if (!output->is_string()) {
        error(output->loc, nullptr, "",
              where + "\"output\" must be an output's name, got " + output->describe());
        return false;
    }
    // "albedo.r" is channel r of output albedo, unless an output is named "albedo.r" itself.
    std::string name = output->string;
    std::string component;
    const auto index_of = [&](const std::string& n) {
        for (size_t i = 0; i < m_output_specs.size(); ++i)
            if (m_output_specs[i].name == n) return static_cast<int>(i);
        return -1;
    };
    int index = index_of(name);
    const size_t dot = name.rfind('.');
    if (index < 0 && dot != std::string::npos && index_of(name.substr(0, dot)) >= 0) {
        component = name.substr(dot + 1);
        name = name.substr(0, dot);
        index = index_of(name);
    }
    if (index < 0) {
        std::vector<std::string> names;
        for (const auto& o : m_output_specs) names.push_back(o.name);
        error(output->loc, nullptr, "", where + "unknown output '" + name + "'" + suggest(name, names));
        return false;
    }
    if (channel) {
        if (!component.empty()) {
            error(channel->loc, nullptr, "",
                  where + "the output '" + output->string + "' already names a channel");
            return false;
        }
        if (!channel->is_string()) {
            error(channel->loc, nullptr, "",
                  where + "\"channel\" must be \"r\", \"g\" or \"b\", got " + channel->describe());
            return false;
        }
        component = channel->string;
    }
    const PendingNode& n = m_nodes[m_index[m_output_specs[static_cast<size_t>(index)].node]];
    const bool colour = n.typed && n.output == ValueType::Color;
    if (!component.empty()) {
        const std::string kComponents = "rgb";
        if (component.size() != 1 || kComponents.find(component[0]) == std::string::npos) {
            error(channel ? channel->loc : output->loc, nullptr, "",
                  where + "a colour output's channel is r, g or b, got '" + component + "'");
            return false;
        }
        if (n.typed && !colour) {
            error(channel ? channel->loc : output->loc, nullptr, "",
                  where + "output '" + name + "' is a float and has no channel '" + component + "'");
            return false;
        }
        ch.component = static_cast<int>(kComponents.find(component[0]));
    } else if (colour) {
        error(output->loc, nullptr, "",
              where + "output '" + name +
                  "' is a colour; one channel holds a float: name one of its channels ('" + name +
                  ".r') or convert it with a 'luminance' node");
        return false;
    }
    ch.output = index;
    return true;
}

const float* Compiler::constant_block(const std::array<float, 3>& v) {
    auto block = std::make_unique<float[]>(3 * kMaxBlock);
    for (int c = 0; c < 3; ++c) std::fill_n(block.get() + c * kMaxBlock, kMaxBlock, v[c]);
    const float* p = block.get();
    m_program->m_constants.push_back(std::move(block));
    return p;
}

namespace {
// Reports from NodeType::check into the diagnostics, with the node's location.
class PendingReporter : public NodeReporter {
public:
    PendingReporter(PendingNode& n, Diagnostics& d) : m_node(n), m_diags(d) {}
    void error(const std::string& field, const std::string& message) override {
        add(Severity::Error, field, message);
    }
    void warning(const std::string& field, const std::string& message) override {
        add(Severity::Warning, field, message);
    }
    bool failed = false;

private:
    void add(Severity s, const std::string& field, const std::string& message) {
        Diagnostic d;
        d.severity = s;
        const auto it = m_node.field_locs.find(field);
        d.loc = it != m_node.field_locs.end() ? it->second : m_node.loc;
        d.node = m_node.display_id.empty() ? m_node.id : m_node.display_id;
        d.node_type = m_node.type->name;
        d.file = m_node.file;
        d.field = field;
        d.message = message;
        m_diags.add(std::move(d));
        if (s == Severity::Error) failed = true;
    }
    PendingNode& m_node;
    Diagnostics& m_diags;
};
}  // namespace

std::vector<bool> Compiler::used_nodes() {
    // Only nodes that some output reaches are compiled; the others are reported as unused.
    std::vector<bool> used(m_nodes.size(), false);
    std::vector<int> work;
    for (const auto& o : m_output_specs) work.push_back(m_index[o.node]);
    while (!work.empty()) {
        const int i = work.back();
        work.pop_back();
        if (used[i]) continue;
        used[i] = true;
        for (const auto& c : m_nodes[i].connections) work.push_back(m_index[c.target]);
    }
    for (size_t i = 0; i < m_nodes.size(); ++i)
        if (!used[i] && m_nodes[i].scope == 0 && !m_nodes[i].graph_input)
            error(m_nodes[i].loc, &m_nodes[i], "", "is not used by any output", Severity::Warning);
    // A sub-graph's unused nodes are its author's business; an unused sub-graph node is not.
    for (const auto& inst : m_instances) {
        if (inst.scope != 0 ||
            std::any_of(used.begin() + static_cast<std::ptrdiff_t>(inst.first),
                        used.begin() + static_cast<std::ptrdiff_t>(inst.end), [](bool u) { return u; }))
            continue;
        PendingNode shown;
        shown.id = inst.id;
        shown.type_name = "graph";
        error(inst.loc, &shown, "", "is not used by any output", Severity::Warning);
    }
    return used;
}

void Compiler::analyse_periods(const std::vector<int>& order, const std::vector<bool>& used) {
    // Which domain periods each node is evaluated at: outputs see the unit domain, and
    // coordinate-moving nodes say what their inputs see. Consumers come before producers
    // in reverse topological order, so each node's set is complete when it is visited.
    if (!m_tileable) return;
    constexpr size_t kMaxPeriods = 64;
    auto add = [](std::vector<Period>& set, const Period& p) {
        if (set.size() > kMaxPeriods) return;  // already too many: reported below
        for (const auto& q : set)
            if (same_period(q, p)) return;
        set.push_back(p);
    };
    for (const auto& o : m_output_specs) add(m_nodes[m_index[o.node]].args.periods, Period{1.0, 1.0, 1.0});
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        PendingNode& n = m_nodes[*it];
        if (!used[*it]) continue;
        if (n.args.periods.size() > kMaxPeriods) {
            error(n.loc, &n, "",
                  "is evaluated at " + std::to_string(n.args.periods.size()) +
                      " different tiling periods (at most " + std::to_string(kMaxPeriods) +
                      "): nest fewer fractals above it, or set \"tileable\": false");
            n.args.periods.resize(kMaxPeriods);
        }
        for (const Period& own : n.args.periods) {
            const std::vector<Period> inner =
                n.type->input_periods ? n.type->input_periods(n.args, own) : std::vector<Period>{own};
            for (const auto& c : n.connections)
                for (const Period& p : inner) add(m_nodes[m_index[c.target]].args.periods, p);
        }
    }
}

void Compiler::check_costs(const std::vector<int>& order, const std::vector<bool>& used) {
    // Evaluations per point: each output evaluates its node once per point, and a node
    // evaluates each input once per domain period it asks for (an octave each, for
    // fractals). Shared results make this an upper bound.
    std::vector<double> evals(m_nodes.size(), 0.0);
    for (const auto& o : m_output_specs) evals[m_index[o.node]] += 1.0;
    double total = 0.0;
    int worst = -1;
    size_t memory = 0;
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int i = *it;
        if (!used[i]) continue;
        PendingNode& n = m_nodes[i];
        total += evals[i];
        if (worst < 0 || evals[i] > evals[worst]) worst = i;
        const double per_input =
            (n.type->input_periods
                 ? static_cast<double>(n.type->input_periods(n.args, Period{1, 1, 1}).size())
                 : 1.0) *
            (n.type->input_evaluations ? n.type->input_evaluations(n.args) : 1.0);
        for (const auto& c : n.connections) evals[m_index[c.target]] += evals[i] * per_input;
        memory += 3 * kMaxBlock * sizeof(float) * n.args.m_inputs.size();  // constant inputs
        if (n.type->memory_bytes) memory += n.type->memory_bytes(n.args);
        if (memory > m_options.max_memory) {
            error(
                n.loc, &n, "",
                "brings the graph's tables to more than " + std::to_string(m_options.max_memory >> 20) +
                    " MiB (noise tables are about 0.8 MiB per noise node and tiling period): use fewer noise "
                    "nodes or nested fractals");
            return;
        }
    }
    if (total > m_options.max_evaluations_per_point && worst >= 0)
        error(m_nodes[worst].loc, &m_nodes[worst], "",
              "is evaluated " + format_field_number(evals[worst]) + " times per point, and the graph " +
                  format_field_number(total) + " times (at most " +
                  format_field_number(m_options.max_evaluations_per_point) +
                  "): nested fractals multiply their octaves");
}

void Compiler::build(const std::vector<int>& order, const std::vector<bool>& used) {
    auto& nodes = m_program->m_nodes;
    std::vector<std::optional<std::array<float, 3>>> folded(m_nodes.size());
    std::vector<double> bandwidth(m_nodes.size(), 0.0);
    for (int i : order) {
        if (!used[i]) continue;
        PendingNode& n = m_nodes[i];
        // Frequency analysis, producers first: what fractal nodes fade by the sample spacing.
        for (const auto& c : n.connections)
            n.args.input_bandwidth = std::max(n.args.input_bandwidth, bandwidth[m_index[c.target]]);
        bandwidth[i] =
            n.type->bandwidth ? n.type->bandwidth(n.args, n.args.input_bandwidth) : n.args.input_bandwidth;
        if (n.graph_input) {
            // An input is what it is given: a constant, or a node whose type is the input's
            // (only a float connected to a colour input needs the node, to broadcast it).
            if (n.connections.empty()) {
                folded[i] = n.args.m_inputs.begin()->second.constant;
                continue;
            }
            const int src = m_index[n.connections.front().target];
            if (folded[src] || m_nodes[src].output == n.output) {
                folded[i] = folded[src];
                n.program_index = m_nodes[src].program_index;
                continue;
            }
        }
        // Resolve connections to program indices, or to the constants they folded into.
        bool all_constant = true;
        std::vector<int> node_inputs;
        for (const auto& c : n.connections) {
            const int src = m_index[c.target];
            InputRef& in = n.args.m_inputs[c.field];
            in.type = m_nodes[src].output;
            if (folded[src]) {
                in.node = -1;
                in.constant = *folded[src];
            } else {
                in.node = m_nodes[src].program_index;
                all_constant = false;
                node_inputs.push_back(in.node);
            }
        }
        for (auto& [name, in] : n.args.m_inputs)
            if (in.is_constant()) in.constant_planes = constant_block(in.constant);

        ProgramNode pn;
        pn.id = n.id;
        pn.type = n.type;
        pn.loc = n.loc;
        pn.file = n.file;
        pn.inputs = std::move(node_inputs);
        pn.output = n.output;
        pn.impl = n.type->create(n.args);
        n.program_index = static_cast<int>(nodes.size());
        nodes.push_back(std::move(pn));

        if (n.type->coordinate_free && all_constant) {
            // Evaluate once on a dummy block: the value is the same at every point.
            EvalContext ctx(*m_program);
            alignas(64) float zero[kMaxBlock] = {};
            const Value v = ctx.eval(n.program_index, ctx.block(zero, zero, zero, 16));
            std::array<float, 3> c{};
            for (int k = 0; k < 3; ++k) c[k] = v.plane(k)[0];
            folded[i] = c;
        }
    }
    for (const auto& o : m_output_specs) {
        const PendingNode& n = m_nodes[m_index[o.node]];
        ProgramOutput out;
        out.name = o.name;
        out.type = n.output;
        // A known material name (albedo, normal, ...) sets the colour space it is stored in.
        const MaterialOutputInfo* material = material_output_info(o.name);
        const bool srgb = material ? material->srgb : n.output == ValueType::Color;
        out.color_space = o.color_space.value_or(srgb ? ColorSpace::Srgb : ColorSpace::Linear);
        out.bit_depth = o.bit_depth;
        out.normal_map =
            n.output == ValueType::Color && (o.normal_convention || (material && material->normal_map));
        out.normal_convention = o.normal_convention.value_or(NormalConvention::OpenGl);
        out.source.type = n.output;
        if (folded[m_index[o.node]]) {
            out.source.constant = *folded[m_index[o.node]];
            out.source.constant_planes = constant_block(out.source.constant);
        } else {
            out.source.node = n.program_index;
        }
        m_program->m_outputs.push_back(out);
    }
    m_program->m_packs = std::move(m_packs);
}

std::unique_ptr<Program> Compiler::run() {
    m_program->m_path = m_file.path;
    read_top_level();
    if (!m_file.root.is_object()) return nullptr;
    resolve_connections();
    const std::vector<int> order = topological_order();
    infer_types(order);
    read_outputs(m_file.root);
    read_pack(m_file.root);
    for (auto& n : m_nodes) {
        if (!n.ok || !n.type || !n.typed) continue;
        if (m_tileable && !n.type->tileable)
            error(
                n.loc, &n, "",
                "does not tile, so the texture may not tile either (set \"tileable\": false to silence this)",
                Severity::Warning);
        if (!n.type->check) continue;
        PendingReporter r(n, m_diags);
        n.type->check(n.args, r);
        if (r.failed) n.ok = false;
    }
    // Files are read only for nodes an output uses, and only once the graph is otherwise valid.
    if (m_diags.has_errors()) return nullptr;
    const std::vector<bool> used = used_nodes();
    for (size_t i = 0; i < m_nodes.size(); ++i) {
        PendingNode& n = m_nodes[i];
        if (!used[i] || !n.type->load) continue;
        PendingReporter r(n, m_diags);
        n.args.resource = n.type->load(n.args, r);
        if (!n.args.resource && !r.failed) r.error("", "could not load its data");
        if (r.failed) n.ok = false;
        if (n.type->input_files)
            for (auto& f : n.type->input_files(n.args))
                m_program->m_input_files.push_back({std::move(f), n.id});
    }
    if (m_diags.has_errors()) return nullptr;
    analyse_periods(order, used);
    if (!m_diags.has_errors()) check_costs(order, used);
    if (m_diags.has_errors()) return nullptr;
    m_program->m_tileable = m_tileable;
    build(order, used);
    return std::move(m_program);
}

std::unique_ptr<Program> compile(const GraphFile& file, const NodeRegistry& registry, Diagnostics& diags,
                                 const CompileOptions& options) {
    Compiler c(file, registry, diags, options);
    return c.run();
}

std::unique_ptr<Program> compile_text(std::string_view text, std::string path, const NodeRegistry& registry,
                                      Diagnostics& diags, const CompileOptions& options) {
    auto file = parse_graph(text, path, diags);
    if (!file) return nullptr;
    return compile(*file, registry, diags, options);
}

}  // namespace texgraph
