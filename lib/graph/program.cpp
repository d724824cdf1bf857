// The Program type's accessors and the public entry points of program.hpp; the compiler
// itself is compiler.hpp and the files it lists.

#include "graph/program.hpp"

#include "graph/compiler.hpp"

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
