// Sub-graph nodes (`"type": "graph"`): their files read (bounded, each once per compile), the
// "inputs" they declare, and their nodes inlined into the including graph with ids prefixed
// by the node's ("rock/ID"), their parameters and inputs set by the node's fields.

#include "graph/subgraph.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>

#include "file/read_file.hpp"
#include "graph/compiler.hpp"

namespace texgraph {

std::optional<JsonValue> read_graph_file(const std::string& path, std::string& error) {
    using Kind = FileReadFailure::Kind;
    FileReadFailure failure;
    const std::optional<std::string> text = read_file(path, kMaxGraphFileBytes, failure);
    if (!text) {
        switch (failure.kind) {
            case Kind::Missing:
                error = "no such file";
                break;
            case Kind::NotRegular:
                error = "not a regular file";
                break;
            case Kind::SizeUnknown:
                error = "cannot read it: " + failure.error.message();
                break;
            case Kind::TooLarge:
                error = "larger than 16 MiB";
                break;
            case Kind::CannotOpen:
            case Kind::CannotRead:
                error = "cannot read it";
                break;
        }
        return std::nullopt;
    }
    JsonError err;
    auto root = parse_json(*text, err);
    if (!root) {
        error = path + ":" + std::to_string(err.loc.line) + ":" + std::to_string(err.loc.column) + ": " +
                err.message;
        return std::nullopt;
    }
    return root;
}

namespace {

constexpr size_t kMaxInputs = 256;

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
                error(f.key_loc, nullptr, "",
                      who + "unknown key \"" + f.key + "\"" + did_you_mean(f.key, kKeys));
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
                      (type->value.is_string() ? did_you_mean(type->value.string, {"float", "color"}) : ""));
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
            n.connections.push_back({"default", connection_target(scope.prefix, w), d.default_value.loc,
                                     d.type == ValueType::Color ? InputType::Color : InputType::Float, w});
            n.args.set_input("default", InputRef{});
        } else {
            InputRef in;
            in.type = d.default_value.is_number() ? ValueType::Float : ValueType::Color;
            for (int c = 0; c < 3; ++c)
                in.constant[c] = static_cast<float>(
                    d.default_value.is_number() ? d.default_value.number : d.default_value.items[c].number);
            n.args.set_input(d.name, in);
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
                      "is not a parameter or an input of sub-graph " + shown +
                          did_you_mean(f.key, field_names));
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
                c.target = connection_target(parent.prefix, c.written);
                c.scope = parent_index;
                c.via = n.display_id;
            }
            if (given.ok)
                scope.given_inputs[f.key] = std::move(given);
            else
                ok = false;  // reported; the node fails, and the input keeps its default meanwhile
        } else if (f.key == "seed") {
            own_seed = parse_seed(value);
            if (!own_seed) {
                error(value.loc, &n, "seed",
                      "must be an integer in [0, " + std::to_string(kMaxSeed) + "], got " + json_text(value));
                ok = false;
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
                      did_you_mean(node->string, scope.names));
        } else {
            out.emplace_back(m.key, node->string);
        }
    }
    return out;
}

bool read_graph_text(const std::string& path, std::string& text, std::string& error) {
    FileReadFailure failure;
    auto bytes = read_file(path, kMaxGraphFileBytes, failure);
    if (bytes) {
        text = std::move(*bytes);
        return true;
    }
    using Kind = FileReadFailure::Kind;
    switch (failure.kind) {
        case Kind::Missing:
            error = path + ": cannot open the graph file: no such file";
            break;
        case Kind::NotRegular:
            error = path + ": not a regular file";
            break;
        case Kind::TooLarge:
            error = path + ": graph files are at most 16 MiB";
            break;
        case Kind::CannotOpen:
            error = path + ": cannot open the graph file" +
                    (failure.open_errno == EACCES ? ": permission denied" : "");
            break;
        case Kind::SizeUnknown:
        case Kind::CannotRead:
            error = path + ": cannot read the graph file";
            break;
    }
    return false;
}

}  // namespace texgraph
