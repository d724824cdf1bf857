// Pattern family (issue 4): filled in by its own change.

#include "nodes/nodes.hpp"

namespace texgraph {

void register_pattern_nodes(NodeRegistry&) {}

}  // namespace texgraph
