#include "nodes/nodes.hpp"

namespace texgraph {

const NodeRegistry& builtin_nodes() {
    static const NodeRegistry registry = [] {
        NodeRegistry r;
        register_noise_nodes(r);
        register_fractal_nodes(r);
        register_math_nodes(r);
        register_color_nodes(r);
        register_coords_nodes(r);
        register_solid_nodes(r);
        register_image_nodes(r);
        register_surface_nodes(r);
        register_pattern_nodes(r);
        register_bombing_nodes(r);
        register_raster_nodes(r);
        register_raster_warp_nodes(r);
        register_raster_flood_nodes(r);
        return r;
    }();
    return registry;
}

bool needs_strings(const NodeType& type) {
    for (const auto& f : type.fields)
        if (f.kind == FieldKind::String && f.required) return true;
    return false;
}

std::string example_graph(const NodeType& type, const std::function<std::string(const FieldSpec&)>& strings,
                          const std::string& extra, bool tileable) {
    std::string fields;
    bool src = false, col = false;
    for (const auto& f : type.fields) {
        if (f.kind == FieldKind::String && f.required)
            fields += ", \"" + f.name + "\": \"" + strings(f) + "\"";
        if (f.kind != FieldKind::Input || !f.required) continue;
        const bool colour = f.input_type == InputType::Color;
        fields += ", \"" + f.name + "\": \"" + (colour ? "col" : "src") + "\"";
        src = true;
        col = col || colour;
    }
    std::string text =
        std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") + ", \"nodes\": {\n";
    if (src)
        text += R"(    "src": {"type": "perlin", "frequency": 4, "seed": 3},)"
                "\n";
    if (col)
        text += R"(    "col": {"type": "ramp", "input": "src", "stops": [[0, [1, 0, 0]], [1, [0, 0.5, 1]]]},)"
                "\n";
    return text + R"(    "n": {"type": ")" + type.name + "\"" + fields + extra +
           "}\n  },\n  \"outputs\": {\"out\": \"n\"}\n}\n";
}

}  // namespace texgraph
