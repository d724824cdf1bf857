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
        return r;
    }();
    return registry;
}

}  // namespace texgraph
