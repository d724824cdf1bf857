// Fuzz target for the files the image node reads (image_file): the input is a whole image
// file (PNG, TIFF, EXR, JPEG, ... told apart by their contents: it is written without a
// known extension, so OpenImageIO tries every reader), compiled into a graph's image node
// and, when it loads, baked at 8x8 with bicubic filtering and mirror wrapping.
// Any crash, sanitizer report, leak, uncaught exception or allocation beyond the limit is a bug.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "work_dir.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& work_dir() { return texgraph::fuzz::work_dir("image"); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const fs::path path = work_dir() / "input.img";
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    const std::string graph = R"({"texgraph": 1, "tileable": false, "nodes": {"im": {"type": "image",
        "path": "input.img", "filter": "bicubic", "wrap": "mirror"}}, "outputs": {"o": "im"}})";
    texgraph::Diagnostics diags;
    const auto program =
        texgraph::compile_text(graph, (work_dir() / "graph.json").string(), texgraph::builtin_nodes(), diags);
    if (!program) return 0;
    texgraph::BakeOptions o;
    o.width = 8;
    o.height = 8;
    o.threads = 1;
    (void)texgraph::bake_2d(*program, o);
    return 0;
}
