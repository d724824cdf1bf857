#pragma once
// What the raster node families (raster.cpp, raster_flood.cpp) declare alike: the
// `resolution` field, the coarser grid it gives, and the common parts of a raster node type.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "graph/stage.hpp"
#include "nodes/nodes.hpp"

namespace texgraph::raster_type {

/// The grid of a node with a `resolution` field: the bake's, or coarser so that its longest
/// side is `resolution` texels.
inline StageGrid coarser_grid(const StageGrid& bake, int resolution) {
    int longest = 0;
    for (int a = 0; a < bake.dims; ++a) longest = std::max(longest, bake.size[a]);
    if (resolution <= 0 || resolution >= longest) return bake;
    StageGrid g = bake;
    const double scale = static_cast<double>(resolution) / longest;
    for (int a = 0; a < bake.dims; ++a)
        g.size[a] = std::max(1, static_cast<int>(std::lround(bake.size[a] * scale)));
    if (bake.spacing > 0.0f) g.spacing = g.block_texel();
    return g;
}

inline FieldSpec resolution_field() {
    return integer_field("resolution", 0, 0, 65536,
                         "The stage's grid: 0 for the bake's (a texel per pixel or voxel); N for at most N "
                         "texels along the longest side, for speed (never finer than the bake).");
}

/// A node type of group "filter" with the given fields and a `resolution` field, whose input
/// is baked over the domain itself (domain period 1) whatever period the node is sampled at.
inline NodeType node_type(std::string name, std::string description, std::vector<FieldSpec> fields) {
    NodeType t;
    t.name = std::move(name);
    t.group = "filter";
    t.description = std::move(description) +
                    " A raster node: its input is baked into a buffer over the bake's domain first "
                    "(docs/graph-format.md, \"Raster stages\").";
    t.fields = std::move(fields);
    t.fields.push_back(resolution_field());
    t.fixed_output = InputType::Any;
    t.input_periods = [](const NodeArgs&, const Period&) { return std::vector<Period>{Period{1, 1, 1}}; };
    return t;
}

}  // namespace texgraph::raster_type
