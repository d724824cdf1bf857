// texgraph report merge REPORT... -o ALL.json: joins the reports of a batch's shards.
//
// Each `texgraph batch --report` holds the jobs of one process (a shard, a --jobs list, a
// rerun). Merged, they say which of the manifest's jobs are done, which failed and which no
// report has, and how to bake the rest: one `--jobs` command for all of them, and, for
// sharded runs, the shards to run again (the `sbatch --array=` list).

#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "batch_resume.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "file/read_file.hpp"
#include "report.hpp"

namespace texgraph::cli {

namespace {

namespace fs = std::filesystem;

struct MergeArgs {
    std::vector<std::string> reports;
    std::string output;
    bool quiet = false;
};

/// "i/N" into i and N (a report's "batch.shard", written by texgraph batch).
bool read_shard(const Json& batch, size_t& index, size_t& count) {
    const auto it = batch.find("shard");
    if (it == batch.end() || !it->is_string()) return false;
    const std::string s = it->get<std::string>();
    const size_t slash = s.find('/');
    if (slash == std::string::npos) return false;
    try {
        index = std::stoul(s.substr(0, slash));
        count = std::stoul(s.substr(slash + 1));
    } catch (const std::exception&) {
        return false;
    }
    return count > 0 && index < count;
}

/// The report path of shard `index` for a rerun: the one given for it, else another shard's
/// with its number replaced ("reports/v.3.json" -> "reports/v.5.json"), else report.INDEX.json.
std::string shard_report_path(const std::map<size_t, std::string>& given, size_t index) {
    if (const auto it = given.find(index); it != given.end()) return it->second;
    for (const auto& [k, path] : given) {
        const std::string mark = "." + std::to_string(k) + ".json";
        if (path.size() >= mark.size() && path.compare(path.size() - mark.size(), mark.size(), mark) == 0)
            return path.substr(0, path.size() - mark.size()) + "." + std::to_string(index) + ".json";
    }
    return "report." + std::to_string(index) + ".json";
}

int run_merge(const MergeArgs& a) {
    struct Seen {
        Json record;
        size_t report;  // index in a.reports
    };
    std::map<size_t, Seen> jobs;
    std::string manifest;
    size_t jobs_in_manifest = 0, shard_count = 0;
    bool one_shard_count = true;
    std::map<size_t, std::string> shard_reports;  // shard index -> its report
    for (size_t r = 0; r < a.reports.size(); ++r) {
        const std::string& path = a.reports[r];
        if (same_path(path, a.output)) {
            print_error(a.output + ": is one of the reports; write the merged report elsewhere");
            return kExitBadInput;
        }
        FileReadFailure failure;
        const auto text = read_file(path, std::uintmax_t{1} << 30, failure);
        if (!text) {
            print_error(path + ": cannot read the report");
            return kExitBadInput;
        }
        Json report;
        try {
            report = Json::parse(*text);
        } catch (const Json::parse_error& e) {
            print_error(path + ": not a texgraph report (" + std::string(e.what()) + ")");
            return kExitBadInput;
        }
        if (!report.is_object() || report.value("texgraph_report", 0) != 1 || !report.contains("jobs") ||
            !report["jobs"].is_array()) {
            print_error(path + ": not a texgraph report (no \"texgraph_report\": 1 and \"jobs\")");
            return kExitBadInput;
        }
        const auto batch = report.find("batch");
        if (batch == report.end() || !batch->is_object() || !(*batch)["manifest"].is_string() ||
            !(*batch)["jobs_in_manifest"].is_number_unsigned()) {
            print_error(path +
                        ": not a report of texgraph batch (no \"batch\" with \"manifest\" and "
                        "\"jobs_in_manifest\")");
            return kExitBadInput;
        }
        const std::string m = (*batch)["manifest"].get<std::string>();
        const size_t n = (*batch)["jobs_in_manifest"].get<size_t>();
        if (r == 0) {
            manifest = m;
            jobs_in_manifest = n;
        } else if ((m != manifest && !same_path(m, manifest)) || n != jobs_in_manifest) {
            print_error(path + ": is a report of " + m + " (" + std::to_string(n) + " jobs), " +
                        a.reports[0] + " of " + manifest + " (" + std::to_string(jobs_in_manifest) +
                        " jobs): reports of one manifest only");
            return kExitBadInput;
        }
        size_t index = 0, count = 0;
        if (read_shard(*batch, index, count)) {
            if (shard_count != 0 && count != shard_count) one_shard_count = false;
            shard_count = count;
            shard_reports[index] = path;
        }
        for (auto& rec : report["jobs"]) {
            if (!rec.is_object() || !rec.contains("job") || !rec["job"].is_number_unsigned() ||
                rec["job"].get<size_t>() >= n) {
                print_error(path + ": a job without a valid \"job\" number (0 to " + std::to_string(n - 1) +
                            ")");
                return kExitBadInput;
            }
            const size_t k = rec["job"].get<size_t>();
            // A later report wins (a rerun comes after the run it repairs), but never a
            // failure over a success: an ok job's files are still in place.
            const auto it = jobs.find(k);
            const bool ok = rec.value("status", std::string()) == "ok";
            if (it == jobs.end() || ok || it->second.record.value("status", std::string()) != "ok")
                jobs[k] = Seen{std::move(rec), r};
        }
    }

    std::vector<size_t> failed, missing, redo;
    Json records = Json::array();
    for (size_t k = 0; k < jobs_in_manifest; ++k) {
        const auto it = jobs.find(k);
        if (it == jobs.end()) {
            missing.push_back(k);
        } else {
            if (it->second.record.value("status", std::string()) != "ok") failed.push_back(k);
            records.push_back(it->second.record);
        }
        if (it == jobs.end() || it->second.record.value("status", std::string()) != "ok") redo.push_back(k);
    }
    const std::string out_stem = (fs::path(a.output).parent_path() / fs::path(a.output).stem()).string();
    Json rerun = nullptr;
    std::vector<std::string> commands;
    if (!redo.empty()) {
        rerun = Json::object();
        const std::string jobs_command = "texgraph batch " + shell_word(manifest) + " --jobs " +
                                         job_list_text(redo) + " --report " +
                                         shell_word(out_stem + ".rerun.json");
        rerun["jobs"] = job_list_text(redo);
        rerun["command"] = jobs_command;
        commands.push_back(jobs_command);
        if (shard_count != 0 && one_shard_count) {
            std::set<size_t> shards;
            for (size_t k : redo) shards.insert(k % shard_count);
            const std::vector<size_t> list(shards.begin(), shards.end());
            Json shard_commands = Json::array();
            for (size_t i : list)
                shard_commands.push_back("texgraph batch " + shell_word(manifest) + " --shard " +
                                         std::to_string(i) + "/" + std::to_string(shard_count) +
                                         " --skip-existing --report " +
                                         shell_word(shard_report_path(shard_reports, i)));
            rerun["shards"] = job_list_text(list);
            rerun["shard_count"] = shard_count;
            rerun["shard_commands"] = shard_commands;
        }
    }
    Json reports = Json::array();
    for (const auto& r : a.reports) reports.push_back(r);
    const Json merge = {{"manifest", manifest},
                        {"jobs_in_manifest", jobs_in_manifest},
                        {"reports", reports},
                        {"complete", redo.empty()},
                        {"ok", jobs_in_manifest - redo.size()},
                        {"failed", failed},
                        {"missing", missing},
                        {"rerun", rerun}};
    std::string error;
    if (!write_report(a.output, std::move(records), {{"merge", merge}}, error)) {
        print_error(error);
        return kExitFailure;
    }
    if (!a.quiet) {
        std::cout << a.output << ": " << jobs_in_manifest << " jobs of " << manifest << " from "
                  << a.reports.size() << " reports: " << jobs_in_manifest - redo.size() << " ok, "
                  << failed.size() << " failed"
                  << (failed.empty() ? "" : " (jobs " + job_list_text(failed) + ")") << ", " << missing.size()
                  << " missing" << (missing.empty() ? "" : " (jobs " + job_list_text(missing) + ")") << "\n";
        if (!redo.empty()) {
            std::cout << "to bake them:\n  " << rerun["command"].get<std::string>() << "\n";
            if (rerun.contains("shards")) {
                std::cout << "or shard by shard (shards " << rerun["shards"].get<std::string>() << " of "
                          << shard_count << "):\n";
                for (const auto& c : rerun["shard_commands"])
                    std::cout << "  " << c.get<std::string>() << "\n";
            }
        }
    }
    return redo.empty() ? kExitOk : kExitFailure;
}

}  // namespace

Run add_report_command(CLI::App& app) {
    auto a = std::make_shared<MergeArgs>();
    auto* cmd = app.add_subcommand("report", "Work with --report files");
    cmd->require_subcommand(1);
    auto* merge = cmd->add_subcommand(
        "merge",
        "Join the reports of a batch's shards; list the jobs missing or failed and how to rerun them");
    merge->add_option("reports", a->reports, "Reports written by texgraph batch --report (any order)")
        ->required()
        ->check(CLI::ExistingFile);
    merge->add_option("-o,--output-path", a->output, "The merged report (JSON)")->required();
    merge->add_flag("-q,--quiet", a->quiet, "No summary");
    return [a] { return run_merge(*a); };
}

}  // namespace texgraph::cli
