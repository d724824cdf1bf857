#pragma once
// What the filter families (raster.cpp, raster_warp.cpp, raster_flood.cpp) share: the grid of a node with a
// `resolution` field, and the metadata every raster node type carries.

#include <string>
#include <vector>

#include "graph/node_type.hpp"
#include "graph/stage.hpp"

namespace texgraph {

/// The grid of a node with a `resolution` field: the bake's, or coarser so that its longest
/// side is `resolution` texels (0: the bake's).
StageGrid coarser_grid(const StageGrid& bake, int resolution);

/// Texels per domain unit along axis a.
inline double texels_per_unit(const StageGrid& g, int a) { return 1.0 / g.texel_size(a); }

/// A raster node type of the filter group: its description gets the raster-node note, its
/// fields the `resolution` field, its output is its input's type, and its inputs are baked
/// over the domain itself (period 1) whatever period the node is sampled at.
NodeType raster_type(std::string name, std::string description, std::vector<FieldSpec> fields);

}  // namespace texgraph
