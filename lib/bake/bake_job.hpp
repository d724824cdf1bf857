#pragma once
// A bake job from its settings to its files: what `texgraph bake` does, and `texgraph batch`
// for each job of a manifest, and any program linking the library that wants the same files.
//
//   settings ──preflight (bake_plan.hpp)──▶ program ──checks──▶ bake (bake.hpp) ──▶ files
//
// Common principles:
// - bake_job() checks everything it can before it bakes: the settings that need no graph
//   first (plan_flat_bake, the volume settings), then it asks for the program, then the
//   outputs, formats, bit depths, paths and the memory the bake needs. A refused job bakes
//   nothing and writes nothing.
// - Every file is written under a temporary name; all are renamed into place only when all were
//   written (WriteTransaction), so a failure leaves no new file and every old one intact.
// - Messages go to a JobLog in the order the job makes them, worded as `texgraph bake` prints
//   them; nothing here prints. The job's record for a report (`--report`) is filled in as the
//   job goes: "name", "profile", "notes", "width", "height", "depth", and "files" when it
//   succeeded (every file written, with its format, size, channels and channel map).
// - 2D jobs are bake_job.cpp, 3D jobs (--size WxHxD: VDB, atlas, stack, DDS volume) volume_job.cpp.

#include <cstddef>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bake/bake_fields.hpp"
#include "bake/material.hpp"
#include "graph/parameters.hpp"
#include "graph/program.hpp"

namespace texgraph {

/// JSON that keeps its keys in the order they were added, as reports are written.
using ReportJson = nlohmann::ordered_json;

/// How a job ended, as `texgraph`'s exit codes: 0, 1 failure while running (a write), 2 bad
/// settings or bad input.
enum class JobStatus { Ok = 0, Failure = 1, BadInput = 2 };

/// Where a job's messages go.
class JobLog {
public:
    virtual ~JobLog() = default;
    /// A problem that ends the job, without a prefix ("--size: expected ...").
    virtual void error(const std::string& message) = 0;
    /// A complete located line ("FILE:LINE:COLUMN: error: node 'n' (perlin): makes NaN ...").
    virtual void diagnostic(const std::string& line) = 0;
    /// Something the user may want to know ("baking the first output 'height' only; ...").
    virtual void note(const std::string& message) = 0;
    /// Strips (2D) or slices (3D) done of all of them, from worker threads, never concurrently.
    virtual void progress(size_t done, size_t total) {
        (void)done;
        (void)total;
    }
};

/// Gives the job's program: compiles `graph` with `overrides` (or takes it from a cache). Null
/// after telling the log why (the compiler's diagnostics).
using ProgramSource = std::function<std::shared_ptr<const Program>(
    const std::string& graph, const std::vector<ParameterOverride>& overrides, JobLog& log)>;

/// The options the commands compile with: `overrides`, named "--set" in messages.
CompileOptions set_flag_compile_options(const std::vector<ParameterOverride>& overrides);

/// Reads and compiles the graph file at `path` with the built-in nodes and `overrides`, giving
/// the log every diagnostic (warnings too when `warnings`). Null when it cannot be read or has
/// errors.
std::unique_ptr<Program> compile_graph_file(const std::string& path,
                                            const std::vector<ParameterOverride>& overrides, bool warnings,
                                            JobLog& log);
/// The ProgramSource of compile_graph_file().
ProgramSource graph_file_source(bool warnings = true);

/// The values of --set flags, "NAME=VALUE" each. nullopt (error set) for one without '=' or a
/// name.
std::optional<std::vector<ParameterOverride>> parse_set_values(const std::vector<std::string>& values,
                                                               std::string& error);

struct JobResult {
    JobStatus status = JobStatus::Failure;
    /// When it succeeded: one line per file (or set of files) written, "wrote PATH (WxH, ...)".
    std::vector<std::string> summary;
    double seconds = 0.0;  // the bake and the writing, not the checks
};

/// Runs one job. `report` receives the job's fields (see above). Throws only what the bake
/// throws (std::bad_alloc).
JobResult bake_job(const BakeSettings& settings, const ProgramSource& program, JobLog& log,
                   ReportJson& report);

/// "r=ao g=roughness b=metallic a=1-roughness" ("gray=height" for one channel): what each
/// channel of an image holds, as files' `texgraph:channels` and the summary lines say.
std::string channel_text(const Program& program, const MaterialImage& img);
/// The same as a report's "channel_map": [{"channel": "r", "output": "ao", "invert": false},
/// {"channel": "a", "constant": 1}, ...] ("component" for a channel of a colour output).
ReportJson channel_json(const Program& program, const MaterialImage& img);

/// Whether a --size names three dimensions (WxHxD): a volume bake.
bool is_volume_size(const std::string& size);

}  // namespace texgraph
