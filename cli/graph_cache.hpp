#pragma once
// Graphs shared by the bakes of one process (texgraph batch): a graph file is read and
// parsed once, and compiled once per set of parameter overrides while its program is among
// the most recently used ones.

#include <cstddef>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graph/parameters.hpp"
#include "graph/program.hpp"

namespace texgraph::cli {

class GraphCache {
public:
    /// How many compiled programs are kept (noise tables make a program up to a few MiB).
    static constexpr size_t kMaxPrograms = 16;
    /// How many parsed graph files are kept.
    static constexpr size_t kMaxFiles = 64;

    /// The graph at `path` compiled with `overrides`, as load_graph() would return it: the
    /// same diagnostics go to stderr on every call (so each bake's messages are complete),
    /// null after printing its errors. Overrides in another order are another set.
    std::shared_ptr<const Program> get(const std::string& path,
                                       const std::vector<ParameterOverride>& overrides,
                                       bool print_warnings = true);

    /// The parsed file (null after printing its error), read once per path.
    const GraphFile* file(const std::string& path);

    /// The names of the graph's "outputs" and "pack" entries, as the file lists them;
    /// nullopt (printing nothing) when the file cannot be read or parsed.
    std::optional<std::vector<std::string>> output_names(const std::string& path);

    /// The graph's declared parameters (those with problems left out: compiling reports
    /// them); nullopt (printing nothing) when the file cannot be read or parsed.
    std::optional<std::vector<ParamDecl>> parameters(const std::string& path);

    /// The names of the files (without extension) that export profile `profile` writes for
    /// the graph and material name `name`, as `texgraph bake --profile` plans them; nullopt
    /// (printing nothing) when the profile is unknown, the graph cannot be compiled or the
    /// plan has errors: the bake then reports them. The graph is compiled with its parameters'
    /// defaults: parameters change values, never which outputs a graph has.
    std::optional<std::vector<std::string>> profile_files(const std::string& path, const std::string& profile,
                                                          const std::string& name);

    /// The program compiled earlier for `path` with `overrides`, if it is still kept; null
    /// otherwise. Compiles nothing, prints nothing and counts as neither compiled nor reused
    /// (a batch reads the files a bake read from it, for the job's content hash).
    const Program* compiled(const std::string& path, const std::vector<ParameterOverride>& overrides) const;

    size_t files_parsed() const { return m_files_parsed; }
    size_t programs_compiled() const { return m_programs_compiled; }
    size_t programs_reused() const { return m_programs_reused; }

private:
    struct File {
        std::string key;  // the path as given
        std::unique_ptr<GraphFile> graph;
        std::string errors;  // why it could not be read or parsed
    };
    struct Compiled {
        std::string key;  // file key and overrides
        std::shared_ptr<const Program> program;
        std::vector<std::string> errors, warnings;
    };
    File& find_file(const std::string& path);
    /// The cache entry of the graph compiled with `overrides` (compiling it if needed), or
    /// null when the file cannot be read or parsed. Prints nothing.
    Compiled* find_program(const std::string& path, const std::vector<ParameterOverride>& overrides);

    std::list<File> m_files;         // most recently used first
    std::list<Compiled> m_programs;  // most recently used first
    size_t m_files_parsed = 0, m_programs_compiled = 0, m_programs_reused = 0;
};

/// load_graph() through `cache` when it is not null.
std::shared_ptr<const Program> load_graph_shared(GraphCache* cache, const std::string& path,
                                                 const std::vector<ParameterOverride>& overrides,
                                                 bool print_warnings = true);

}  // namespace texgraph::cli
