// texgraph batch MANIFEST.json [--shard i/N] [--report r.json]: many bakes in one process.
//
// The manifest expands into a numbered list of jobs (manifest.hpp); --shard i/N bakes the
// jobs k with k % N == i, so N processes started with i = 0..N-1 (a Slurm job array, a
// Kubernetes Indexed Job, GNU parallel) bake the whole list between them, each file once,
// with no coordinator. Every job is a `texgraph bake` of its own (bake.hpp): the same
// files, bit for bit. The graphs are shared: a file is parsed once, and a program is
// compiled once for the jobs that give it the same parameters.

#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "bake.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "graph_cache.hpp"
#include "manifest.hpp"
#include "report.hpp"

namespace texgraph::cli {

namespace {

struct BatchArgs {
    std::string manifest;
    std::string shard;  // "i/N", 0 <= i < N
    std::string report;
    std::string max_memory;
    int threads = 0;
    bool quiet = false;
    bool list = false;
};

/// "i/N" with 0 <= i < N <= kMaxBatchJobs.
bool parse_shard(const std::string& s, size_t& index, size_t& count) {
    const size_t slash = s.find('/');
    if (slash == std::string::npos) return false;
    auto parse = [](const std::string& t, size_t& v) {
        if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos) return false;
        v = std::stoul(t);
        return true;
    };
    return parse(s.substr(0, slash), index) && parse(s.substr(slash + 1), count) && count >= 1 &&
           count <= kMaxBatchJobs && index < count;
}

int run_batch(const BatchArgs& b) {
    size_t shard = 0, shards = 1;
    if (!b.shard.empty() && !parse_shard(b.shard, shard, shards)) {
        print_error(
            "--shard: expected i/N with 0 <= i < N (0-based, e.g. --shard 0/4 ... --shard 3/4), got '" +
            b.shard + "'");
        return kExitBadInput;
    }
    if (!b.max_memory.empty() && !parse_max_memory(b.max_memory)) return kExitBadInput;
    // The graphs' files are parsed once, for the same-path check and then for the bakes.
    GraphCache graphs;
    const auto jobs = read_manifest(
        b.manifest, [&](const std::string& graph) { return graphs.output_names(graph); },
        [&](const std::string& graph) { return graphs.parameters(graph); },
        [&](const std::string& graph, const std::string& profile, const std::string& name) {
            return graphs.profile_files(graph, profile, name);
        });
    if (!jobs) return kExitBadInput;
    if (!b.report.empty()) {
        if (same_path(b.report, b.manifest)) {
            print_error(b.report + ": --report would overwrite the manifest");
            return kExitBadInput;
        }
        for (const auto& j : *jobs)
            for (const auto& key : j.output_keys)
                if (same_path(key, b.report)) {
                    print_error(b.report + ": --report names a file that job " + std::to_string(j.index) +
                                " writes");
                    return kExitBadInput;
                }
    }
    std::vector<const BatchJob*> mine;
    for (const auto& j : *jobs)
        if (j.index % shards == shard) mine.push_back(&j);

    if (b.list) {
        for (const BatchJob* j : mine) std::cout << j->index << ": " << bake_command_line(*j) << "\n";
        return kExitOk;
    }

    Json records = Json::array();
    std::vector<size_t> failed;
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t n = 0; n < mine.size(); ++n) {
        const BatchJob& j = *mine[n];
        BakeArgs a = j.args;
        a.threads = b.threads;
        a.quiet = b.quiet;
        a.max_memory = b.max_memory;
        a.report = b.report;
        a.graphs = &graphs;
        Json rec = {{"job", j.index},
                    {"manifest_job", j.source},
                    {"graph", a.graph},
                    {"name", j.name},
                    {"size", a.size}};
        rec["seed"] = j.seed ? Json(*j.seed) : Json(nullptr);
        Json params = Json::object();
        for (const auto& [k, v] : j.parameters) params[k] = Json::parse(v);
        rec["parameters"] = params;
        if (!a.region.empty()) rec["region"] = a.region;
        if (j.tile) rec["tile"] = *j.tile;
        rec["output_path"] = a.output_path;
        const int code = run_reported_job(a, rec);
        if (code != kExitOk) failed.push_back(j.index);
        if (!b.quiet)
            std::cout << "[" << n + 1 << "/" << mine.size() << "] job " << j.index << " (" << j.name
                      << "): " << (code == kExitOk ? "ok" : "failed, exit code " + std::to_string(code))
                      << ", " << rec["seconds"].get<double>() << " s" << std::endl;
        records.push_back(std::move(rec));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    int code = failed.empty() ? kExitOk : kExitFailure;
    if (!failed.empty()) {
        std::string list;
        for (size_t k = 0; k < failed.size() && k < 20; ++k)
            list += (k ? ", " : "") + std::to_string(failed[k]);
        if (failed.size() > 20) list += ", ...";
        print_error(std::to_string(failed.size()) + " of " + std::to_string(mine.size()) +
                    " jobs failed (jobs " + list + ")" + (b.report.empty() ? "" : "; see " + b.report));
    }
    if (!b.report.empty()) {
        Json batch = {{"manifest", b.manifest},
                      {"shard", b.shard.empty() ? Json(nullptr) : Json(b.shard)},
                      {"jobs_in_manifest", jobs->size()},
                      {"jobs", mine.size()},
                      {"ok", mine.size() - failed.size()},
                      {"failed", failed.size()},
                      {"exit_code", code},
                      {"seconds", seconds},
                      {"graphs",
                       {{"files_parsed", graphs.files_parsed()},
                        {"programs_compiled", graphs.programs_compiled()},
                        {"programs_reused", graphs.programs_reused()}}}};
        std::string error;
        if (!write_report(b.report, std::move(records), {{"batch", batch}}, error)) {
            print_error(error);
            code = kExitFailure;
        }
    }
    if (!b.quiet)
        std::cout << "batch: " << mine.size() << " of " << jobs->size() << " jobs"
                  << (b.shard.empty() ? "" : " (shard " + b.shard + ")") << ", "
                  << mine.size() - failed.size() << " ok, " << failed.size() << " failed, in " << seconds
                  << " s; graphs: " << graphs.files_parsed() << " parsed, " << graphs.programs_compiled()
                  << " compiled, " << graphs.programs_reused() << " reused\n";
    return code;
}

}  // namespace

Run add_batch_command(CLI::App& app) {
    auto args = std::make_shared<BatchArgs>();
    auto* cmd =
        app.add_subcommand("batch", "Bake the jobs of a manifest (seed ranges, parameter grids, tiles)");
    cmd->add_option("manifest", args->manifest, "Manifest file (JSON; docs/scale-out.md)")->required();
    cmd->add_option("--shard", args->shard,
                    "Bake only slice i of N (0-based, 0 <= i < N): the jobs k with k % N == i, e.g. --shard "
                    "${SLURM_ARRAY_TASK_ID}/N");
    cmd->add_option(
        "--report", args->report,
        "Write a JSON report: every job of the shard with its parameters, seed, files, time, status "
        "and messages");
    cmd->add_option("--threads", args->threads, "Worker threads of each bake (default: all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bars, summaries or per-job lines");
    cmd->add_option("--max-memory", args->max_memory,
                    "Refuse jobs that need more memory than this: 512M, 4G, ... (default: half of this "
                    "machine's memory)");
    cmd->add_flag(
        "--list,--dry-run", args->list,
        "Print the expanded jobs of the shard (number: the equivalent texgraph bake command) and bake "
        "nothing");
    return [args] { return run_batch(*args); };
}

}  // namespace texgraph::cli
