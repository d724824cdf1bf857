#pragma once
// Batch manifests (texgraph batch): jobs that expand into bakes. docs/scale-out.md has the
// format; in short:
//
//   {"texgraph_batch": 1,
//    "defaults": {"size": 512, "output": "out/{name}_{seed}.png"},
//    "jobs": [{"graph": "marble.json", "seed": {"from": 1, "to": 100},
//              "grid": {"grain": [0.2, 0.5]}, "set": {"scale": 2}}]}
//
// A manifest job expands into one bake per seed, per combination of grid values and per
// tile, in this order: seeds outermost (ascending), then the grid (the first key varies
// slowest, the last fastest, values in file order), then tiles (rows top to bottom, each
// left to right). Manifest jobs expand in file order; the expanded jobs are numbered from 0.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bake.hpp"
#include "graph/diagnostics.hpp"
#include "graph/parameters.hpp"

namespace texgraph::cli {

/// At most this many expanded jobs per manifest.
inline constexpr size_t kMaxBatchJobs = 100000;
/// Manifest files are at most this large.
inline constexpr size_t kMaxManifestBytes = size_t{16} << 20;

/// One bake of an expanded manifest.
struct BatchJob {
    size_t index = 0;   // in the expanded list, from 0
    size_t source = 0;  // the manifest job it came from ("jobs"[source])
    SourceLoc loc;      // of that manifest job
    std::string name;   // {name}
    std::optional<int64_t> seed;
    /// Parameter values (from "set" and "grid") as JSON text, by name in byte order.
    std::vector<std::pair<std::string, std::string>> parameters;
    std::optional<int> tile;  // {tile}, when the job has "tiles"
    /// The bake: graph and output paths as the process opens them (relative to the
    /// manifest's folder, joined to it), every flag, and sets for the parameters and seed.
    BakeArgs args;
    /// Where the output files of this job go for the same-path check: the -o pattern made
    /// absolute, with {output} when the names cannot be told.
    std::vector<std::string> output_keys;
};

/// Reads `path` and expands it, printing every problem found (located: "FILE:LINE:COLUMN:
/// error: jobs[2]: field 'seed': ..."). nullopt when there were errors; nothing is baked then.
/// `output_names(graph)` gives the names {output} can become for a graph (its outputs and
/// packed images), or nullopt when they cannot be told; without it, or then, {output}
/// stands for any file name in the same-path check.
using OutputNames = std::function<std::optional<std::vector<std::string>>(const std::string& graph)>;
/// `parameters(graph)` gives the graph's declared parameters, or nullopt when the file cannot
/// be read (its bakes then fail on their own); with it, "set" and "grid" names and values
/// are checked against the declarations before anything is baked.
using GraphParameters = std::function<std::optional<std::vector<ParamDecl>>(const std::string& graph)>;
/// `profile_files(graph, profile, name)` gives the names {output} becomes under an export
/// profile (the profile's file names for the graph's outputs and that material name, without
/// extension), or nullopt when they cannot be told; without it, or then, a profile job's
/// {output} (or its folder) stands for any file name in the same-path check.
using ProfileFiles = std::function<std::optional<std::vector<std::string>>(
    const std::string& graph, const std::string& profile, const std::string& name)>;
std::optional<std::vector<BatchJob>> read_manifest(const std::string& path,
                                                   const OutputNames& output_names = {},
                                                   const GraphParameters& parameters = {},
                                                   const ProfileFiles& profile_files = {});

/// The `texgraph bake` command line that bakes `job` on its own (the same files, bit for bit).
std::string bake_command_line(const BatchJob& job);

}  // namespace texgraph::cli
