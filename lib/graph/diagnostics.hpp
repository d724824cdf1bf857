#pragma once
// Diagnostics: every problem found in a graph file, each with its source location.
//
// Formatted as `file:line:column: error: node 'turb' (turbulence): field 'octaves' ...`,
// the order editors and CI annotators jump to. lib/ never prints: callers format and print.

#include <set>
#include <string>
#include <vector>

namespace texgraph {

/// A position in a source file; line and column start at 1 (0 means unknown).
/// Columns count bytes, as compilers do.
struct SourceLoc {
    int line = 0;
    int column = 0;
};

enum class Severity { Error, Warning };

struct Diagnostic {
    Severity severity = Severity::Error;
    SourceLoc loc;
    std::string node;       // node id, empty when the problem is not about a node
    std::string node_type;  // the node's type name, if known
    std::string field;      // field name, empty when not about a field
    std::string message;    // the sentence after "field 'x' "/"node 'x' (type): "
    /// The file the problem is in when it is not the Diagnostics' own: a sub-graph file,
    /// as the including file names it (relative to the current folder).
    std::string file;
};

class Diagnostics {
public:
    explicit Diagnostics(std::string file = "<input>") : m_file(std::move(file)) {}

    const std::string& file() const { return m_file; }
    void error(SourceLoc loc, std::string message);
    void warning(SourceLoc loc, std::string message);
    /// Adds d. A diagnostic in another file (a sub-graph used by several nodes) that is
    /// exactly like one already added is dropped: each instance would repeat it.
    void add(Diagnostic d);

    const std::vector<Diagnostic>& items() const { return m_items; }
    bool has_errors() const;
    size_t error_count() const;

    /// One line per diagnostic, in the order found, each ending with '\n'.
    std::string format() const;
    /// One diagnostic, without the trailing newline.
    std::string format(const Diagnostic& d) const;

private:
    std::string m_file;
    std::vector<Diagnostic> m_items;
    std::set<std::string> m_other_files;  // formatted, for add()'s duplicates
};

/// " (did you mean 'x'?)" for the candidate closest to `word` within a small edit distance,
/// or "" when none is close.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace texgraph
