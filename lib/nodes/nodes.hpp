#pragma once
// The node families. Each family file ends with its register_<family>_nodes(); the one list
// of families is builtin_nodes() in nodes.cpp. No static self-registration.

#include "graph/node_type.hpp"

namespace texgraph {

void register_noise_nodes(NodeRegistry& registry);
void register_fractal_nodes(NodeRegistry& registry);
void register_math_nodes(NodeRegistry& registry);
void register_color_nodes(NodeRegistry& registry);
void register_coords_nodes(NodeRegistry& registry);
void register_solid_nodes(NodeRegistry& registry);
void register_image_nodes(NodeRegistry& registry);
void register_surface_nodes(NodeRegistry& registry);
void register_pattern_nodes(NodeRegistry& registry);
void register_bombing_nodes(NodeRegistry& registry);

/// Every built-in node type (built on first use; thread-safe; lives for the program).
const NodeRegistry& builtin_nodes();

}  // namespace texgraph
