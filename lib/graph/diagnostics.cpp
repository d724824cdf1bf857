#include "graph/diagnostics.hpp"

#include <algorithm>

namespace texgraph {

namespace {

size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

}  // namespace

// A candidate that shares no letter with the word ('q' -> 'a') is no suggestion.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
    // Names are short; a long word gets no suggestion (and no quadratic comparison).
    if (word.size() > 64) return "";
    const std::string* best = nullptr;
    size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
    for (const auto& c : candidates) {
        const size_t gap = c.size() > word.size() ? c.size() - word.size() : word.size() - c.size();
        if (gap >= best_d) continue;  // the distance is at least the length difference
        const size_t d = edit_distance(word, c);
        if (d < best_d && d < std::max(word.size(), c.size())) {
            best_d = d;
            best = &c;
        }
    }
    return best ? " (did you mean '" + *best + "'?)" : "";
}

void Diagnostics::error(SourceLoc loc, std::string message) {
    m_items.push_back({Severity::Error, loc, {}, {}, {}, std::move(message), {}});
}

void Diagnostics::warning(SourceLoc loc, std::string message) {
    m_items.push_back({Severity::Warning, loc, {}, {}, {}, std::move(message), {}});
}

void Diagnostics::add(Diagnostic d) {
    if (!d.file.empty() && !m_other_files.insert(format(d)).second) return;
    m_items.push_back(std::move(d));
}

bool Diagnostics::has_errors() const { return error_count() > 0; }

size_t Diagnostics::error_count() const {
    size_t n = 0;
    for (const auto& d : m_items) n += d.severity == Severity::Error ? 1 : 0;
    return n;
}

std::string Diagnostics::format(const Diagnostic& d) const {
    std::string s = d.file.empty() ? m_file : d.file;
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
