// Bombing family (issue 4): filled in by its own change.

#include "nodes/nodes.hpp"

namespace texgraph {

void register_bombing_nodes(NodeRegistry&) {}

}  // namespace texgraph
