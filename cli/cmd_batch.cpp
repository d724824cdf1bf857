// texgraph batch MANIFEST.json [--shard i/N] [--report r.json]: many bakes in one process.
//
// The manifest expands into a numbered list of jobs (manifest.hpp); --shard i/N bakes the
// jobs k with k % N == i, so N processes started with i = 0..N-1 (a Slurm job array, a
// Kubernetes Indexed Job, GNU parallel) bake the whole list between them, each file once,
// with no coordinator. Every job is a `texgraph bake` of its own (bake.hpp): the same
// files, bit for bit. The graphs are shared: a file is parsed once, and a program is
// compiled once for the jobs that give it the same parameters. --skip-existing keeps the
// files of jobs that the earlier report shows baked from the same graph, version and fields
// (batch_resume.hpp); --retry N bakes a failed job again; --jobs bakes a list of jobs.

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "bake.hpp"
#include "batch_resume.hpp"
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
    std::string jobs;  // "3,5,10-12"
    int threads = 0;
    int retry = 0;
    bool quiet = false;
    bool list = false;
    bool skip_existing = false;
};

/// How often a running batch rewrites its report at most, so that a process stopped half
/// way (preempted, cancelled, its node lost) leaves the record of the jobs it finished.
constexpr double kReportInterval = 1.0;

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
    if (!b.jobs.empty() && !b.shard.empty()) {
        print_error("--jobs and --shard: give one of them (a --jobs list is already a slice)");
        return kExitBadInput;
    }
    std::vector<const BatchJob*> mine;
    if (!b.jobs.empty()) {
        const auto list = parse_job_list(b.jobs);
        if (!list) {
            print_error("--jobs: expected job numbers and ranges from 0, e.g. --jobs 3,5,10-12, got '" +
                        b.jobs + "'");
            return kExitBadInput;
        }
        for (size_t k : *list) {
            if (k >= jobs->size()) {
                print_error("--jobs: job " + std::to_string(k) + " is not in " + b.manifest +
                            " (it expands into " + std::to_string(jobs->size()) + " jobs, 0 to " +
                            std::to_string(jobs->size() - 1) + ")");
                return kExitBadInput;
            }
            mine.push_back(&(*jobs)[k]);
        }
    } else {
        for (const auto& j : *jobs)
            if (j.index % shards == shard) mine.push_back(&j);
    }

    if (b.list) {
        for (const BatchJob* j : mine) std::cout << j->index << ": " << bake_command_line(*j) << "\n";
        return kExitOk;
    }

    // The earlier run's records, read before the report is first rewritten.
    std::map<size_t, Json> earlier;
    if (b.skip_existing) {
        if (b.report.empty()) {
            print_error(
                "--skip-existing: needs --report PATH, the report of the earlier run (it is read, then "
                "rewritten)");
            return kExitBadInput;
        }
        if (std::string error; !read_report_records(b.report, earlier, error)) {
            print_error("--skip-existing: " + error);
            return kExitBadInput;
        }
    }

    Json records = Json::array();
    std::vector<size_t> failed;
    size_t skipped = 0, retried = 0;
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    auto batch_member = [&](bool complete, const Json& code) {
        return Json{{"manifest", b.manifest},
                    {"shard", b.shard.empty() ? Json(nullptr) : Json(b.shard)},
                    {"selected_jobs", b.jobs.empty() ? Json(nullptr) : Json(b.jobs)},
                    {"texgraph_version", kTexgraphVersion},
                    {"complete", complete},
                    {"jobs_in_manifest", jobs->size()},
                    {"jobs", mine.size()},
                    {"ok", records.size() - failed.size()},
                    {"failed", failed.size()},
                    {"skipped", skipped},
                    {"retried", retried},
                    {"exit_code", code},
                    {"seconds", elapsed()},
                    {"graphs",
                     {{"files_parsed", graphs.files_parsed()},
                      {"programs_compiled", graphs.programs_compiled()},
                      {"programs_reused", graphs.programs_reused()}}}};
    };
    double last_write = 0;
    for (size_t n = 0; n < mine.size(); ++n) {
        if (!b.report.empty() && n > 0 && elapsed() - last_write >= kReportInterval) {
            // The jobs done so far, and the earlier records of those still to come: a run
            // stopped now loses nothing a rerun with --skip-existing could keep.
            Json so_far = records;
            for (size_t k = n; k < mine.size(); ++k)
                if (const auto it = earlier.find(mine[k]->index); it != earlier.end())
                    so_far.push_back(it->second);
            std::string error;
            if (!write_report(b.report, std::move(so_far), {{"batch", batch_member(false, nullptr)}}, error))
                print_error(error);
            last_write = elapsed();
        }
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
        rec["command"] = bake_command_line(j);
        rec["texgraph_version"] = kTexgraphVersion;
        const std::string progress = "[" + std::to_string(n + 1) + "/" + std::to_string(mine.size()) +
                                     "] job " + std::to_string(j.index) + " (" + j.name + "): ";
        if (b.skip_existing) {
            const auto it = earlier.find(j.index);
            const auto reason = rebake_reason(it == earlier.end() ? nullptr : &it->second, rec["command"]);
            if (!reason) {
                Json kept = it->second;
                kept["resume"] = "skipped";
                kept.erase("resume_reason");
                ++skipped;
                if (!b.quiet)
                    std::cout << progress << "skipped, its files are from the same graph and fields\n";
                records.push_back(std::move(kept));
                continue;
            }
            rec["resume"] = "baked";
            rec["resume_reason"] = *reason;
            if (!b.quiet) std::cout << progress << "baking again: " << *reason << std::endl;
        }
        // A failure while running (exit 1: a full disk, a lost mount, memory) may pass; bad
        // input (exit 2: the graph, a value) fails the same way every time.
        Json attempt_errors = Json::array();
        int code = kExitFailure, attempts = 0;
        Json done;
        while (true) {
            done = rec;
            code = run_reported_job(a, done);
            ++attempts;
            if (code != kExitFailure || attempts > b.retry) break;
            attempt_errors.push_back(done["errors"]);
            if (!b.quiet)
                std::cout << progress << "failed, exit code 1; retrying (attempt " << attempts + 1 << " of "
                          << b.retry + 1 << ")" << std::endl;
        }
        if (b.retry > 0) {
            done["attempts"] = attempts;
            if (!attempt_errors.empty()) done["attempt_errors"] = attempt_errors;
            if (attempts > 1) ++retried;
        }
        if (code == kExitOk) {
            // What the files were made from: the graph and every file it read.
            std::vector<std::string> inputs = {a.graph};
            const auto overrides = parse_set_flags(a.sets);
            const Program* program = overrides ? graphs.compiled(a.graph, *overrides) : nullptr;
            Json listed = Json::array();
            if (program)
                for (const auto& f : program->input_files()) {
                    inputs.push_back(f.path);
                    listed.push_back(f.path);
                }
            done["input_files"] = listed;
            done["graph_hash"] = program ? Json(content_hash(inputs)) : Json(nullptr);
        } else {
            failed.push_back(j.index);
        }
        if (!b.quiet)
            std::cout << progress << (code == kExitOk ? "ok" : "failed, exit code " + std::to_string(code))
                      << ", " << done["seconds"].get<double>() << " s" << std::endl;
        records.push_back(std::move(done));
    }
    const double seconds = elapsed();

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
        const Json batch = batch_member(true, code);
        std::string error;
        if (!write_report(b.report, std::move(records), {{"batch", batch}}, error)) {
            print_error(error);
            code = kExitFailure;
        }
    }
    if (!b.quiet)
        std::cout << "batch: " << mine.size() << " of " << jobs->size() << " jobs"
                  << (b.shard.empty() ? "" : " (shard " + b.shard + ")") << ", "
                  << mine.size() - failed.size() << " ok"
                  << (b.skip_existing ? " (" + std::to_string(skipped) + " skipped as unchanged)" : "")
                  << (retried ? ", " + std::to_string(retried) + " retried" : "") << ", " << failed.size()
                  << " failed, in " << seconds << " s; graphs: " << graphs.files_parsed() << " parsed, "
                  << graphs.programs_compiled() << " compiled, " << graphs.programs_reused() << " reused\n";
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
    cmd->add_option("--jobs", args->jobs,
                    "Bake only these jobs: numbers and ranges from 0, e.g. --jobs 3,5,10-12 (what texgraph "
                    "report merge lists to rerun); not with --shard");
    cmd->add_flag("--skip-existing", args->skip_existing,
                  "Keep the files of jobs that the --report of the earlier run shows baked, with the same "
                  "graph content, texgraph version and job fields, and whose files are all there; bake the "
                  "others");
    cmd->add_option("--retry", args->retry,
                    "Bake a job that failed while running (exit code 1) up to N more times (default 0)")
        ->check(CLI::Range(0, 100));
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
