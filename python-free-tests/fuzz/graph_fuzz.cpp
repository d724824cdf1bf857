// Fuzz target: the graph file path from text to pixels. Parses, validates and compiles the
// input against the built-in nodes; a graph that compiles is baked at 8x8 and evaluated on
// one block of 3D points (raster stages at 16x16), so the kernels see every field value
// validation lets through.
// Any crash, sanitizer report, leak or uncaught exception is a bug.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace texgraph;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    // Relative paths in file-reading nodes resolve into a folder that does not exist.
    const std::string path = "/nonexistent-texgraph-fuzz/fuzz.json";
    Diagnostics diags(path);
    CompileOptions options;
    options.max_memory = size_t{64} << 20;  // the bound is what is tested, not its size
    // Raster nodes evaluated outside a bake (the 3D points below) bake their stages at this
    // size, not at 1024^2: a dilation of radius 0.5 there is seconds under the sanitizers.
    options.unbound_stage_size = 16;
    auto program = compile_text(text, path, builtin_nodes(), diags, options);
    (void)diags.format();
    if (!program) return 0;

    BakeOptions bake;
    bake.width = 8;
    bake.height = 8;
    bake.threads = 1;
    (void)bake_2d(*program, bake);

    // 3D points, including the awkward ones: negative, large, on lattice planes.
    alignas(64) float x[32], y[32], z[32];
    for (int i = 0; i < 32; ++i) {
        x[i] = -3.0f + 0.37f * static_cast<float>(i);
        y[i] = i % 2 ? 1e4f : 0.5f;
        z[i] = static_cast<float>(i % 5) * 0.25f;
    }
    EvalContext ctx(*program);
    const Block block = ctx.block(x, y, z, 32);
    for (const auto& out : program->outputs()) (void)ctx.input(out.source, block);
    return 0;
}
