// The file header: the top-level keys of a graph file (the compiled file's and each
// sub-graph's) other than "nodes", "outputs" and "pack": the format version, "tileable",
// "name", "description", "seed" and "parameters" (a sub-graph's "inputs" are read by
// subgraph.cpp). Unknown top-level keys are errors.

#include <algorithm>
#include <filesystem>

#include "graph/compiler.hpp"

namespace texgraph {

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
            error(m.key_loc, nullptr, "",
                  "unknown top-level key \"" + m.key + "\"" + did_you_mean(m.key, kKeys));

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
        const std::optional<uint64_t> value = parse_seed(v);
        if (!value)
            error(
                v.loc, nullptr, "",
                "\"seed\" must be an integer in [0, " + std::to_string(kMaxSeed) + "], got " + v.describe());
        else if (top)
            scope.seed = value;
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

}  // namespace texgraph
