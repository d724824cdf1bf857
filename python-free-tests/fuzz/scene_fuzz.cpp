// Fuzz target: preview scene files (`texgraph preview --scene`). Parses the input as a scene
// file; a scene that parses has every setting checked against its field's kind, and its
// values are printed back through the table (as the CLI merges them with the flags), so
// every value the parser lets through is read once more. Any crash, sanitizer report, leak
// or uncaught exception is a bug.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "raster/scene_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace texgraph;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    // Relative paths resolve into a folder that does not exist; nothing is opened.
    const std::string path = "/nonexistent-texgraph-fuzz/scene.json";
    Diagnostics diags(path);
    const auto settings = parse_scene(text, path, diags);
    (void)diags.format();
    if (!settings) return 0;
    // Copy every setting into fresh defaults, as `flags override the file` does.
    PreviewSettings merged;
    for (const auto& f : scene_fields()) copy_setting(f, *settings, merged);
    if (merged.size.empty() != settings->size.empty() || merged.mesh != settings->mesh) __builtin_trap();
    return 0;
}
