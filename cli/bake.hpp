#pragma once
// texgraph bake's arguments and the bake of one job, shared by `bake` and `batch`.

#include <string>
#include <vector>

#include "bake/bake_fields.hpp"
#include "bake/bake_job.hpp"
#include "bake/bake_plan.hpp"
#include "bake/material.hpp"
#include "report.hpp"

namespace texgraph::cli {

class GraphCache;

/// Everything `texgraph bake` takes (lib/bake/bake_fields.hpp: one table of the settings drives
/// the flags, the manifest fields and bake_command_line), and where its program comes from.
struct BakeArgs : BakeSettings {
    /// Where compiled graphs come from: null reads and compiles the graph (load_graph).
    GraphCache* graphs = nullptr;
};

/// Bakes one job (2D, or 3D for a --size WxHxD), printing its errors and (unless quiet) its
/// summary. Adds what it wrote to `report` (the fields of a report's job: "name", "width",
/// "height", "files", ...). Returns the exit code.
int run_bake_job(const BakeArgs& args, Json& report);

/// run_bake_job with the job's record completed whatever the outcome: "status" ("ok" or
/// "failed"), "exit_code", "seconds", "errors" and "messages" (what it printed to stderr),
/// "files" (empty unless it succeeded). An exception from the bake is a failed job with its
/// message, exit code 1. Returns the exit code.
int run_reported_job(const BakeArgs& args, Json& job);

}  // namespace texgraph::cli
