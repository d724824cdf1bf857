#include "graph/diagnostics.hpp"

namespace texgraph {

void Diagnostics::error(SourceLoc loc, std::string message) {
    m_items.push_back({Severity::Error, loc, {}, {}, {}, std::move(message)});
}

void Diagnostics::warning(SourceLoc loc, std::string message) {
    m_items.push_back({Severity::Warning, loc, {}, {}, {}, std::move(message)});
}

bool Diagnostics::has_errors() const { return error_count() > 0; }

size_t Diagnostics::error_count() const {
    size_t n = 0;
    for (const auto& d : m_items) n += d.severity == Severity::Error ? 1 : 0;
    return n;
}

std::string Diagnostics::format(const Diagnostic& d) const {
    std::string s = m_file;
    if (d.loc.line > 0) {
        s += ':';
        s += std::to_string(d.loc.line);
        s += ':';
        s += std::to_string(d.loc.column);
    }
    s += d.severity == Severity::Error ? ": error: " : ": warning: ";
    if (!d.node.empty()) {
        s += "node '" + d.node + "'";
        if (!d.node_type.empty()) s += " (" + d.node_type + ")";
        s += ": ";
    }
    if (!d.field.empty()) s += "field '" + d.field + "' ";
    s += d.message;
    return s;
}

std::string Diagnostics::format() const {
    std::string s;
    for (const auto& d : m_items) s += format(d) + "\n";
    return s;
}

}  // namespace texgraph
