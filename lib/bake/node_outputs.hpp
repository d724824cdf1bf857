#pragma once
// Any node's result as an output: `texgraph bake --node ID` and `texgraph watch` bake nodes
// that the graph file declares no output for.
//
// The graph's parsed tree is changed before it is compiled, never the compiler: a copy of the
// GraphFile whose "outputs" name the chosen nodes (and whose "pack" is gone) compiles into a
// Program with one output per chosen node, through the same checks as any graph.
//
// Common principles:
// - An output made for node ID is named ID ("rock.height" for a sub-graph node's output
//   "rock:height"). Where the file declares an output of that node, the output made for it
//   takes that output's colour space, bit depth and normal convention; else it is linear.
// - Locations in the copy are the file's own: a diagnostic about the made output points at
//   the node's id in "nodes".

#include <optional>
#include <string>
#include <vector>

#include "bake/bake_job.hpp"
#include "graph/diagnostics.hpp"
#include "graph/program.hpp"

namespace texgraph {

/// The ids of the file's own nodes (the keys of its "nodes"), in file order; empty when it
/// has no "nodes" object.
std::vector<std::string> graph_node_ids(const GraphFile& file);

/// The output name with_node_outputs() gives node `node`: ':' becomes '.'.
std::string node_output_name(const std::string& node);

/// A copy of `file` whose outputs are `nodes` (each an id of "nodes", or "ID:OUTPUT" for an
/// output of a sub-graph node) and which packs nothing. nullopt, with `error` set ("no node
/// 'bse' (did you mean 'base'?)"), when one is not a node of the file.
std::optional<GraphFile> with_node_outputs(const GraphFile& file, const std::vector<std::string>& nodes,
                                           std::string& error);

/// Whether `d` is the compiler's "is not used by any output" warning, which a graph compiled
/// for some of its nodes gives for every other node.
bool is_unused_node_warning(const Diagnostic& d);

/// The ProgramSource of `texgraph bake --node ID`: reads the graph file, makes ID its only
/// output, compiles it with the overrides and gives the log the diagnostics (warnings too
/// when `warnings`, but never the unused-node ones). "--node: GRAPH has no node ..." when ID
/// is not a node of the file.
ProgramSource node_program_source(const std::string& node, bool warnings = true);

}  // namespace texgraph
