#pragma once
// The node families. Each family file ends with its register_<family>_nodes(); the one list
// of families is builtin_nodes() in nodes.cpp. No static self-registration.

#include <functional>
#include <string>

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
void register_raster_nodes(NodeRegistry& registry);
void register_raster_warp_nodes(NodeRegistry& registry);
void register_raster_flood_nodes(NodeRegistry& registry);

/// Every built-in node type (built on first use; thread-safe; lives for the program).
const NodeRegistry& builtin_nodes();

/// A graph file showing a node of type `type` with its default fields, id "n", as the one
/// output "out": its required inputs are fed by node "src", a perlin noise of frequency 4
/// (floats), or "col", a red-to-blue ramp of it (colours); `strings` gives the value of each
/// required text field (a file path, say). `extra` is appended to the node's fields
/// (`, "seed": 3`). The node reference's pictures and the conformance tests use it.
std::string example_graph(const NodeType& type, const std::function<std::string(const FieldSpec&)>& strings,
                          const std::string& extra = "", bool tileable = true);
/// Whether the type has required text fields (example_graph then needs `strings`).
bool needs_strings(const NodeType& type);

}  // namespace texgraph
