// Compiler::run(): the order of the stages (compiler.hpp lists them), the checks of every
// node type, the loading of the files the used nodes read, and the messages all stages use.

#include "graph/compiler.hpp"

#include <cctype>

namespace texgraph {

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

std::string loc_text(const std::string& file, SourceLoc loc) {
    return file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
}

std::string connection_target(const std::string& prefix, const std::string& written) {
    return written.find('/') != std::string::npos ? "/" + written : prefix + written;
}

void Compiler::error(SourceLoc loc, const PendingNode* n, const std::string& field, std::string message,
                     Severity sev) {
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

std::unique_ptr<Program> Compiler::run() {
    m_program->m_path = m_file.path;
    read_top_level();
    if (!m_file.root.is_object()) return nullptr;
    resolve_connections();
    const std::vector<int> order = topological_order();
    infer_types(order);
    read_outputs(m_file.root);
    read_pack(m_file.root);
    // Which nodes the outputs use, and the warnings about the others, whatever errors there are.
    const std::vector<bool> used = used_nodes();
    for (size_t i = 0; i < m_nodes.size(); ++i) {
        PendingNode& n = m_nodes[i];
        if (!n.ok || !n.type || !n.typed) continue;
        // Only a node that an output uses can keep the texture from tiling.
        if (m_tileable && !n.type->tileable && used[i])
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
    cut_stages();
    return std::move(m_program);
}

}  // namespace texgraph
