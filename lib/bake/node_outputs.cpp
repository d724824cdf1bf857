#include "bake/node_outputs.hpp"

#include <algorithm>

#include "file/read_file.hpp"
#include "graph/subgraph.hpp"
#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

const JsonValue* nodes_object(const GraphFile& file) {
    if (!file.root.is_object()) return nullptr;
    const JsonValue::Member* m = file.root.find("nodes");
    return m && m->value.is_object() ? &m->value : nullptr;
}

JsonValue string_value(const std::string& s, SourceLoc loc) {
    JsonValue v;
    v.kind = JsonValue::Kind::String;
    v.string = s;
    v.loc = loc;
    return v;
}

/// The node an output's value names ("base" or {"node": "base", ...}), or "".
std::string output_node(const JsonValue& v) {
    if (v.is_string()) return v.string;
    if (v.is_object())
        if (const JsonValue::Member* n = v.find("node"); n && n->value.is_string()) return n->value.string;
    return "";
}

}  // namespace

std::vector<std::string> graph_node_ids(const GraphFile& file) {
    std::vector<std::string> ids;
    if (const JsonValue* nodes = nodes_object(file))
        for (const auto& m : nodes->members) ids.push_back(m.key);
    return ids;
}

std::string node_output_name(const std::string& node) {
    std::string name = node;
    std::replace(name.begin(), name.end(), ':', '.');
    return name;
}

std::optional<GraphFile> with_node_outputs(const GraphFile& file, const std::vector<std::string>& nodes,
                                           std::string& error) {
    const JsonValue* declared = nodes_object(file);
    const std::vector<std::string> ids = graph_node_ids(file);
    JsonValue outputs;
    outputs.kind = JsonValue::Kind::Object;
    for (const std::string& node : nodes) {
        const std::string id = node.substr(0, node.find(':'));
        const auto it = std::find(ids.begin(), ids.end(), id);
        if (it == ids.end() || id.empty() || (node.find(':') != std::string::npos && node.back() == ':')) {
            error = "no node '" + node + "'" + did_you_mean(node, ids);
            return std::nullopt;
        }
        const JsonValue::Member& m = declared->members[static_cast<size_t>(it - ids.begin())];
        JsonValue::Member out{node_output_name(node), m.key_loc, string_value(node, m.key_loc)};
        // A declared output of the node lends its colour space and depth.
        if (const JsonValue::Member* o = file.root.find("outputs"); o && o->value.is_object())
            for (const auto& d : o->value.members)
                if (output_node(d.value) == node && d.value.is_object()) {
                    out.value = d.value;
                    break;
                }
        outputs.members.push_back(std::move(out));
    }
    GraphFile copy{file.path, file.root};
    auto& members = copy.root.members;
    members.erase(
        std::remove_if(members.begin(), members.end(),
                       [](const JsonValue::Member& m) { return m.key == "outputs" || m.key == "pack"; }),
        members.end());
    members.push_back({"outputs", file.root.loc, std::move(outputs)});
    return copy;
}

bool is_unused_node_warning(const Diagnostic& d) {
    return d.severity == Severity::Warning && d.message == "is not used by any output";
}

ProgramSource node_program_source(const std::string& node, bool warnings) {
    return [node, warnings](const std::string& path, const std::vector<ParameterOverride>& overrides,
                            JobLog& log) -> std::shared_ptr<const Program> {
        std::string text, error;
        if (!read_graph_text(path, text, error)) {
            log.error(error);
            return nullptr;
        }
        Diagnostics diags(path);
        std::unique_ptr<Program> program;
        if (auto file = parse_graph(text, path, diags)) {
            auto copy = with_node_outputs(*file, {node}, error);
            if (!copy) {
                log.error("--node: " + path + " has " + error);
                return nullptr;
            }
            program = compile(*copy, builtin_nodes(), diags, set_flag_compile_options(overrides));
        }
        for (const auto& d : diags.items())
            if (d.severity == Severity::Error || (warnings && !is_unused_node_warning(d)))
                log.diagnostic(diags.format(d));
        if (!program && !diags.has_errors()) log.error(path + ": the graph did not compile");
        return program;
    };
}

}  // namespace texgraph
