// Stage 9: the graph cut at its raster nodes (graph/stage.hpp). Every program node whose
// kernel is a RasterNode becomes a stage, producers first (program order is topological),
// and learns its program index, by which its kernel finds its buffer. Coordinate-free nodes
// (point-wise arithmetic) evaluate their inputs at their own points; a region's need passes
// through them unchanged, and through any other node it becomes the whole grid.

#include <algorithm>

#include "graph/compiler.hpp"
#include "graph/stage.hpp"

namespace texgraph {

void Compiler::cut_stages() {
    auto plan = std::make_shared<StagePlan>();
    auto& nodes = m_program->m_nodes;
    for (size_t i = 0; i < nodes.size(); ++i) {
        auto* raster = dynamic_cast<RasterNode*>(nodes[i].impl.get());
        if (!raster) continue;
        raster->set_program_index(static_cast<int>(i));
        plan->stages.push_back({static_cast<int>(i), raster});
    }
    if (plan->stages.empty()) return;  // point-wise: baked exactly as before
    plan->unbound_size = std::max(1, m_options.unbound_stage_size);
    plan->same_points.resize(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) plan->same_points[i] = nodes[i].type->coordinate_free;
    m_program->m_stage_plan = std::move(plan);
}

}  // namespace texgraph
