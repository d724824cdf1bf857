// texgraph bake GRAPH.json --size 1024 -o marble.png: evaluate a graph into image files (a 3D
// --size WxHxD bakes a volume instead). The job itself is lib/bake/bake_job.hpp's; the command
// parses its flags, prints its messages and summary, and writes its report.

#include <chrono>
#include <iostream>
#include <memory>

#include "bake.hpp"
#include "bake/bake_job.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "graph_cache.hpp"
#include "report.hpp"

namespace texgraph::cli {

namespace {

int run_bake(const BakeArgs& a) {
    if (is_volume_size(a.size) && (!a.profile.empty() || !a.name.empty())) {
        print_error(std::string(!a.profile.empty() ? "--profile" : "--name") +
                    " applies to 2D bakes (give --size W or WxH)");
        return kExitBadInput;
    }
    if (a.report.empty()) {
        Json unused;
        return run_bake_job(a, unused);
    }
    // The job as the table of bake settings writes it back (bake_fields.hpp): the command that
    // bakes it again.
    Json job = {{"graph", a.graph}, {"command", bake_command_line(a)}};
    const int code = run_reported_job(a, job);
    std::string error;
    if (!write_report(a.report, Json::array({std::move(job)}), Json::object(), error)) {
        print_error(error);
        return code == kExitOk ? kExitFailure : code;
    }
    return code;
}

}  // namespace

int run_reported_job(const BakeArgs& a, Json& job) {
    // The job's record, whatever the outcome, with what went to stderr.
    job["status"] = "failed";
    job["exit_code"] = kExitFailure;
    job["seconds"] = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    int code;
    std::string captured;
    {
        StderrCapture capture;
        try {
            code = run_bake_job(a, job);
        } catch (const std::bad_alloc&) {
            print_error("out of memory");
            code = kExitFailure;
        } catch (const std::exception& e) {
            print_error(e.what());
            code = kExitFailure;
        }
        captured = capture.text();
    }
    job["status"] = code == kExitOk ? "ok" : "failed";
    job["exit_code"] = code;
    job["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    add_messages(job, captured);
    if (!job.contains("files")) job["files"] = Json::array();
    return code;
}

int run_bake_job(const BakeArgs& a, Json& report) {
    PrintingLog log(a.quiet);
    const ProgramSource source = [&a](const std::string& graph,
                                      const std::vector<ParameterOverride>& overrides,
                                      JobLog&) { return load_graph_shared(a.graphs, graph, overrides); };
    const JobResult result = bake_job(a, source, log, report);
    if (result.status == JobStatus::Ok && !a.quiet) {
        for (const auto& line : result.summary) std::cout << line << "\n";
        std::cout << "baked in " << result.seconds << " s\n";
    }
    return static_cast<int>(result.status);
}

Run add_bake_command(CLI::App& app) {
    auto args = std::make_shared<BakeArgs>();
    auto* cmd = app.add_subcommand("bake", "Bake a graph's outputs into image files");
    BakeSettings& settings = *args;
    for (const BakeField& f : bake_fields()) {
        CLI::Option* opt = nullptr;
        if (const auto* b = std::get_if<bool BakeSettings::*>(&f.member)) {
            opt = cmd->add_flag(f.flag, settings.*(*b), f.help);
        } else if (const auto* i = std::get_if<int BakeSettings::*>(&f.member)) {
            opt = cmd->add_option(f.flag, settings.*(*i), f.help)
                      ->check(CLI::Range(static_cast<int>(f.min), static_cast<int>(f.max)));
        } else if (const auto* l = std::get_if<std::vector<std::string> BakeSettings::*>(&f.member)) {
            opt = cmd->add_option(f.flag, settings.*(*l), f.help)->allow_extra_args(false);
        } else {
            opt = cmd->add_option(f.flag, settings.*std::get<std::string BakeSettings::*>(f.member), f.help);
        }
        if (f.required) opt->required();
    }
    return [args] { return run_bake(*args); };
}

}  // namespace texgraph::cli
