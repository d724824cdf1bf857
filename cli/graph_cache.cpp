#include "graph_cache.hpp"

#include <iostream>

#include "bake/material.hpp"
#include "common.hpp"
#include "graph/subgraph.hpp"
#include "nodes/nodes.hpp"

namespace texgraph::cli {

namespace {

/// Moves the element at `it` to the front of `list` and drops the oldest beyond `limit`.
template <class T>
T& touch(std::list<T>& list, typename std::list<T>::iterator it, size_t limit) {
    list.splice(list.begin(), list, it);
    while (list.size() > limit) list.pop_back();
    return list.front();
}

/// A program's cache key: the file, then each override; '\n' and '\0' cannot end a name or
/// value early because the lengths are part of it.
std::string program_key(const std::string& file_key, const std::vector<ParameterOverride>& overrides) {
    std::string key = file_key;
    for (const auto& o : overrides)
        key += "\n" + std::to_string(o.name.size()) + ":" + o.name + std::to_string(o.value.size()) + ":" +
               o.value;
    return key;
}

}  // namespace

GraphCache::File& GraphCache::find_file(const std::string& path) {
    // By the path as given: the program keeps it, and messages and sub-graph paths use it.
    const std::string& key = path;
    for (auto it = m_files.begin(); it != m_files.end(); ++it)
        if (it->key == key) return touch(m_files, it, kMaxFiles);
    File f;
    f.key = key;
    std::string text, error;
    ++m_files_parsed;
    if (!read_graph_text(path, text, error)) {
        f.errors = "texgraph: error: " + error + "\n";
    } else {
        Diagnostics diags(path);
        if (auto parsed = parse_graph(text, path, diags))
            f.graph = std::make_unique<GraphFile>(std::move(*parsed));
        else
            f.errors = diags.format();
        if (!f.graph && f.errors.empty())
            f.errors = "texgraph: error: " + path + ": the graph did not parse\n";
    }
    m_files.push_front(std::move(f));
    return touch(m_files, m_files.begin(), kMaxFiles);
}

const GraphFile* GraphCache::file(const std::string& path) {
    File& f = find_file(path);
    std::cerr << f.errors;
    return f.graph.get();
}

std::optional<std::vector<std::string>> GraphCache::output_names(const std::string& path) {
    const File& f = find_file(path);
    if (!f.graph || !f.graph->root.is_object()) return std::nullopt;
    std::vector<std::string> names;
    for (const char* key : {"outputs", "pack"})
        if (const auto* m = f.graph->root.find(key); m && m->value.is_object())
            for (const auto& o : m->value.members) names.push_back(o.key);
    if (names.empty()) return std::nullopt;
    return names;
}

std::optional<std::vector<ParamDecl>> GraphCache::parameters(const std::string& path) {
    const File& f = find_file(path);
    if (!f.graph || !f.graph->root.is_object()) return std::nullopt;
    const auto* p = f.graph->root.find("parameters");
    if (!p) return std::vector<ParamDecl>{};
    return read_parameter_declarations(p->value, [](SourceLoc, const std::string&) {});
}

GraphCache::Compiled* GraphCache::find_program(const std::string& path,
                                               const std::vector<ParameterOverride>& overrides) {
    File& f = find_file(path);
    if (!f.graph) return nullptr;
    const std::string key = program_key(f.key, overrides);
    auto it = m_programs.begin();
    while (it != m_programs.end() && it->key != key) ++it;
    if (it != m_programs.end()) {
        ++m_programs_reused;
    } else {
        ++m_programs_compiled;
        Compiled c;
        c.key = key;
        Diagnostics diags(path);
        c.program = compile(*f.graph, builtin_nodes(), diags, set_flag_compile_options(overrides));
        for (const auto& d : diags.items())
            (d.severity == Severity::Error ? c.errors : c.warnings).push_back(diags.format(d));
        if (!c.program && c.errors.empty())
            c.errors.push_back("texgraph: error: " + path + ": the graph did not compile");
        m_programs.push_front(std::move(c));
        it = m_programs.begin();
    }
    return &touch(m_programs, it, kMaxPrograms);
}

const Program* GraphCache::compiled(const std::string& path,
                                    const std::vector<ParameterOverride>& overrides) const {
    const std::string key = program_key(path, overrides);
    for (const auto& c : m_programs)
        if (c.key == key) return c.program.get();
    return nullptr;
}

std::shared_ptr<const Program> GraphCache::get(const std::string& path,
                                               const std::vector<ParameterOverride>& overrides,
                                               bool print_warnings) {
    const Compiled* c = find_program(path, overrides);
    if (!c) {
        std::cerr << find_file(path).errors;
        return nullptr;
    }
    for (const auto& e : c->errors) std::cerr << e << "\n";
    if (print_warnings)
        for (const auto& w : c->warnings) std::cerr << w << "\n";
    return c->program;
}

std::optional<std::vector<std::string>> GraphCache::profile_files(const std::string& path,
                                                                  const std::string& profile,
                                                                  const std::string& name) {
    const auto p = parse_profile(profile);
    if (!p) return std::nullopt;
    const Compiled* c = find_program(path, {});
    if (!c || !c->program) return std::nullopt;
    const ProfilePlan plan = plan_profile(*p, *c->program, name);
    if (!plan.errors.empty()) return std::nullopt;
    std::vector<std::string> names;
    for (const auto& img : plan.images) names.push_back(img.name);
    return names;
}

std::shared_ptr<const Program> load_graph_shared(GraphCache* cache, const std::string& path,
                                                 const std::vector<ParameterOverride>& overrides,
                                                 bool print_warnings) {
    if (cache) return cache->get(path, overrides, print_warnings);
    return load_graph(path, print_warnings, overrides);
}

}  // namespace texgraph::cli
