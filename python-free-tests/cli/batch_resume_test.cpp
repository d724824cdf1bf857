// Resuming batches end to end: --skip-existing keeps exactly the jobs whose earlier record
// matches (and says why it bakes the others), --retry bakes a failed job again, --jobs bakes
// a list, and `texgraph report merge` joins shard reports and gives the commands that bake
// what is missing or failed.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::quote;
using test::read_file;
using test::write_file;
using Json = nlohmann::json;

constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

struct CliResult {
    int status = -1;
    std::string out, err;
};

/// Runs `texgraph ARGS` (ARGS already quoted) in `dir`, capturing stdout and stderr apart.
CliResult texgraph(const fs::path& dir, const std::string& args) {
    static std::atomic<int> counter{0};
    const fs::path out_file =
        fs::temp_directory_path() /
        ("texgraph-resume-stdout-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    CliResult r;
    r.status = test::run_command("(cd " + quote(dir.string()) + " && " + quote(test::texgraph_binary()) +
                                     " " + args + " > " + quote(out_file.string()) + ")",
                                 &r.err);
    r.out = read_file(out_file);
    fs::remove(out_file);
    return r;
}

/// A folder with a copy of the parameters sample and a manifest of 4 small jobs (0..3, one
/// file each) and, with `failing`, a fifth job whose output folder is a file (exit 1).
fs::path make_batch(bool failing = false) {
    const fs::path dir = test::temp_dir();
    fs::copy_file(fs::path(test::source_dir()) / "samples/parameters.json", dir / "stone.json");
    write_file(dir / "afile", "not a folder\n");
    write_file(dir / "m.json", std::string(R"({"texgraph_batch": 1,
  "defaults": {"graph": "stone.json", "size": 16, "outputs": ["height"]},
  "jobs": [{"seed": {"from": 1, "to": 3}, "output": "out/s{seed}.png"},
           {"grid": {"grain": [6]}, "output": "out/g{grain}.png"})") +
                                   (failing ? R"(,
           {"output": "afile/x.png"})"
                                            : "") +
                                   "]}");
    return dir;
}

Json report(const fs::path& path) { return Json::parse(read_file(path)); }

/// job number -> (resume, resume_reason) of a report.
std::map<int, std::pair<std::string, std::string>> resumes(const Json& rep) {
    std::map<int, std::pair<std::string, std::string>> m;
    for (const auto& j : rep["jobs"])
        m[j["job"].get<int>()] = {j.value("resume", ""), j.value("resume_reason", "")};
    return m;
}

TEST(BatchResume, SkipExistingKeepsUnchangedJobsAndSaysWhyItBakesTheOthers) {
    const fs::path dir = make_batch();
    auto r = texgraph(dir, "batch m.json -q --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    auto rep = report(dir / "r.json");
    ASSERT_EQ(rep["jobs"].size(), 4u);
    for (const auto& j : rep["jobs"]) {
        EXPECT_EQ(j["texgraph_version"], "0.1.0");
        EXPECT_EQ(j["graph_hash"].get<std::string>().rfind("fnv1a64:", 0), 0u) << j["graph_hash"];
        EXPECT_EQ(j["input_files"], Json::array());
        EXPECT_TRUE(contains(j["command"], "texgraph bake stone.json --size 16")) << j["command"];
    }
    std::map<std::string, fs::file_time_type> written;
    for (const auto& e : fs::directory_iterator(dir / "out"))
        written[e.path().string()] = e.last_write_time();

    // Nothing changed: every job kept, no file written again.
    r = texgraph(dir, "batch m.json --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_TRUE(contains(r.out, "[1/4] job 0 (stone): skipped, its files are from the same graph and fields"))
        << r.out;
    EXPECT_TRUE(contains(r.out, "4 ok (4 skipped as unchanged), 0 failed")) << r.out;
    for (const auto& e : fs::directory_iterator(dir / "out"))
        EXPECT_EQ(e.last_write_time(), written.at(e.path().string())) << e.path() << " was written again";
    rep = report(dir / "r.json");
    EXPECT_EQ(rep["batch"]["skipped"], 4);
    EXPECT_EQ(rep["batch"]["ok"], 4);
    for (const auto& [job, resume] : resumes(rep)) EXPECT_EQ(resume.first, "skipped") << job;

    // A missing file: that job only.
    fs::remove(dir / "out/s2.png");
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    auto res = resumes(report(dir / "r.json"));
    EXPECT_EQ(res[1], std::make_pair(std::string("baked"), std::string("out/s2.png is missing")));
    for (int k : {0, 2, 3}) EXPECT_EQ(res[k].first, "skipped") << k;
    EXPECT_TRUE(fs::exists(dir / "out/s2.png"));

    // Another texgraph version in the record: baked again.
    rep = report(dir / "r.json");
    rep["jobs"][2]["texgraph_version"] = "0.0.9";
    write_file(dir / "r.json", rep.dump());
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    res = resumes(report(dir / "r.json"));
    EXPECT_EQ(res[2].second, "the earlier run was texgraph 0.0.9, this is 0.1.0");
    EXPECT_EQ(res[0].first, "skipped");

    // A changed job field (the grid value in the manifest): that job, with the old command.
    std::string manifest = read_file(dir / "m.json");
    manifest.replace(manifest.find("[6]"), 3, "[7]");
    write_file(dir / "m.json", manifest);
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    res = resumes(report(dir / "r.json"));
    EXPECT_EQ(res[3].second.rfind("its fields changed (earlier: texgraph bake stone.json", 0), 0u)
        << res[3].second;
    EXPECT_EQ(res[0].first, "skipped");

    // The graph's bytes changed (still the same graph): every job.
    write_file(dir / "stone.json", read_file(dir / "stone.json") + "\n");
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    for (const auto& [job, resume] : resumes(report(dir / "r.json")))
        EXPECT_EQ(resume,
                  std::make_pair(std::string("baked"), std::string("the graph or a file it reads changed")))
            << job;

    // A failed job is baked again.
    rep = report(dir / "r.json");
    rep["jobs"][0]["status"] = "failed";
    write_file(dir / "r.json", rep.dump());
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_EQ(resumes(report(dir / "r.json"))[0].second, "it failed in the earlier run");
}

TEST(BatchResume, SkipExistingNeedsAReadableReport) {
    const fs::path dir = make_batch();
    auto r = texgraph(dir, "batch m.json -q --skip-existing");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "error: --skip-existing: needs --report PATH, the report of the earlier run"))
        << r.err;
    write_file(dir / "r.json", "{\"jobs\": 3}");
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "error: --skip-existing: r.json: not a texgraph report")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << "nothing is baked";
    EXPECT_EQ(read_file(dir / "r.json"), "{\"jobs\": 3}");
    // No earlier report at all: everything is baked, each saying so.
    fs::remove(dir / "r.json");
    r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    for (const auto& [job, resume] : resumes(report(dir / "r.json")))
        EXPECT_EQ(resume.second, "not in the earlier report") << job;
}

TEST(BatchResume, AStoppedBatchLeavesTheReportOfItsFinishedJobs) {
    const fs::path dir = test::temp_dir();
    fs::copy_file(fs::path(test::source_dir()) / "samples/parameters.json", dir / "stone.json");
    // 80 jobs: seconds of work even on a fast, idle machine (at 192^2 they took 0.8 s in all, less
    // than the second before the first report is written), so that the batch is stopped in the
    // middle.
    write_file(dir / "m.json", R"({"texgraph_batch": 1, "jobs": [{"graph": "stone.json", "size": 512,
      "seed": {"from": 1, "to": 80}, "outputs": ["height"], "output": "out/{seed}.png"}]})");
    const std::string cmd = "cd " + quote(dir.string()) + " && exec " + quote(test::texgraph_binary()) +
                            " batch m.json -q --threads 1 --report r.json 2> err.txt";
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    ASSERT_GT(pid, 0);
    // The report appears during the run (after the first job that ends a second in).
    bool seen = false;
    for (int i = 0; i < 12000 && !seen; ++i) {
        seen = fs::exists(dir / "r.json");
        if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(seen) << "no report during the run";
    kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << read_file(dir / "err.txt");
    EXPECT_TRUE(contains(read_file(dir / "err.txt"), "texgraph: stopped by SIGTERM"))
        << read_file(dir / "err.txt");
    auto rep = report(dir / "r.json");
    EXPECT_EQ(rep["batch"]["complete"], false);
    EXPECT_EQ(rep["batch"]["exit_code"], nullptr);
    const size_t recorded = rep["jobs"].size();
    ASSERT_GT(recorded, 0u);
    ASSERT_LT(recorded, 80u) << "the batch finished before it was stopped";
    for (const auto& j : rep["jobs"]) EXPECT_TRUE(fs::exists(dir / j["files"][0]["path"].get<std::string>()));
    for (const auto& e : fs::recursive_directory_iterator(dir))
        EXPECT_FALSE(contains(e.path().filename().string(), ".tmp-")) << e.path();

    // The rerun keeps every recorded job and bakes the rest.
    const auto r = texgraph(dir, "batch m.json -q --skip-existing --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    rep = report(dir / "r.json");
    EXPECT_EQ(rep["batch"]["complete"], true);
    EXPECT_EQ(rep["batch"]["skipped"], recorded);
    EXPECT_EQ(rep["batch"]["ok"], 80);
}

TEST(BatchResume, RetryBakesAJobThatFailedWhileRunningAgain) {
    const fs::path dir = make_batch(true);
    auto r = texgraph(dir, "batch m.json --retry 2 --report r.json");
    EXPECT_EQ(r.status, kExitFailure);
    EXPECT_TRUE(contains(r.out, "[5/5] job 4 (stone): failed, exit code 1; retrying (attempt 2 of 3)"))
        << r.out;
    EXPECT_TRUE(contains(r.out, "[5/5] job 4 (stone): failed, exit code 1; retrying (attempt 3 of 3)"))
        << r.out;
    const auto rep = report(dir / "r.json");
    EXPECT_EQ(rep["batch"]["failed"], 1);
    EXPECT_EQ(rep["batch"]["retried"], 1);
    const auto& j = rep["jobs"][4];
    EXPECT_EQ(j["attempts"], 3);
    ASSERT_EQ(j["attempt_errors"].size(), 2u);
    EXPECT_EQ(j["attempt_errors"][0][0],
              "texgraph: error: afile: cannot create the output folder: Not a directory");
    EXPECT_EQ(j["errors"][0], j["attempt_errors"][0][0]);
    EXPECT_EQ(rep["jobs"][0]["attempts"], 1);
    // Bad input fails the same way every time: not retried.
    write_file(dir / "m2.json",
               R"({"texgraph_batch": 1, "jobs": [{"graph": "missing.json", "output": "o.png"}]})");
    r = texgraph(dir, "batch m2.json -q --retry 3 --report r2.json");
    EXPECT_EQ(r.status, kExitFailure);
    EXPECT_EQ(report(dir / "r2.json")["jobs"][0]["attempts"], 1);
    EXPECT_EQ(report(dir / "r2.json")["jobs"][0]["exit_code"], kExitBadInput);
}

TEST(BatchResume, JobsBakesTheListedJobsOnly) {
    const fs::path dir = make_batch();
    auto r = texgraph(dir, "batch m.json -q --jobs 3,0-1 --report r.json");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    EXPECT_TRUE(fs::exists(dir / "out/s1.png") && fs::exists(dir / "out/s2.png") &&
                fs::exists(dir / "out/g6.png"));
    EXPECT_FALSE(fs::exists(dir / "out/s3.png"));
    const auto rep = report(dir / "r.json");
    EXPECT_EQ(rep["batch"]["selected_jobs"], "3,0-1");
    ASSERT_EQ(rep["jobs"].size(), 3u);
    EXPECT_EQ(rep["jobs"][0]["job"], 0);
    EXPECT_EQ(rep["jobs"][2]["job"], 3);
    r = texgraph(dir, "batch m.json -q --jobs 2,4");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "error: --jobs: job 4 is not in m.json (it expands into 4 jobs, 0 to 3)"))
        << r.err;
    r = texgraph(dir, "batch m.json -q --jobs 1-x");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err,
                         "error: --jobs: expected job numbers and ranges from 0, e.g. --jobs 3,5,10-12, got "
                         "'1-x'"))
        << r.err;
    r = texgraph(dir, "batch m.json -q --jobs 1 --shard 0/2");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "error: --jobs and --shard: give one of them")) << r.err;
}

TEST(ReportMerge, ListsMissingAndFailedJobsWithTheCommandsThatBakeThem) {
    const fs::path dir = make_batch(true);  // jobs 0..4, job 4 fails
    // Shards 0 and 1 of 3 ran; shard 2 (jobs 2) did not.
    for (int i : {0, 1})
        texgraph(dir, "batch m.json -q --shard " + std::to_string(i) + "/3 --report reports/r." +
                          std::to_string(i) + ".json");
    auto r = texgraph(dir, "report merge reports/r.0.json reports/r.1.json -o all.json");
    EXPECT_EQ(r.status, kExitFailure) << r.err;
    EXPECT_TRUE(contains(r.out,
                         "all.json: 5 jobs of m.json from 2 reports: 3 ok, 1 failed (jobs 4), 1 missing "
                         "(jobs 2)"))
        << r.out;
    auto all = report(dir / "all.json");
    EXPECT_EQ(all["merge"]["complete"], false);
    EXPECT_EQ(all["merge"]["failed"], Json::array({4}));
    EXPECT_EQ(all["merge"]["missing"], Json::array({2}));
    EXPECT_EQ(all["merge"]["rerun"]["jobs"], "2,4");
    EXPECT_EQ(all["merge"]["rerun"]["command"], "texgraph batch m.json --jobs 2,4 --report all.rerun.json");
    EXPECT_EQ(all["merge"]["rerun"]["shards"], "1,2");
    EXPECT_EQ(all["merge"]["rerun"]["shard_commands"],
              Json::array({"texgraph batch m.json --shard 1/3 --skip-existing --report reports/r.1.json",
                           "texgraph batch m.json --shard 2/3 --skip-existing --report reports/r.2.json"}));
    ASSERT_EQ(all["jobs"].size(), 4u);
    EXPECT_EQ(all["jobs"][2]["job"], 3);

    // The listed shard commands, with the failing job's folder repaired, complete the set.
    fs::remove(dir / "afile");
    for (const auto& c : all["merge"]["rerun"]["shard_commands"]) {
        const std::string cmd = c.get<std::string>();
        ASSERT_EQ(texgraph(dir, cmd.substr(std::string("texgraph ").size()) + " -q").status, kExitOk) << cmd;
    }
    r = texgraph(dir, "report merge reports/r.0.json reports/r.1.json reports/r.2.json -o all.json");
    EXPECT_EQ(r.status, kExitOk) << r.out << r.err;
    all = report(dir / "all.json");
    EXPECT_EQ(all["merge"]["complete"], true);
    EXPECT_EQ(all["merge"]["ok"], 5);
    EXPECT_EQ(all["merge"]["rerun"], nullptr);
    ASSERT_EQ(all["jobs"].size(), 5u);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(all["jobs"][k]["status"], "ok") << k;
    EXPECT_TRUE(fs::exists(dir / "afile/x.png"));
}

TEST(ReportMerge, RefusesReportsOfOtherManifestsAndOtherFiles) {
    const fs::path dir = make_batch();
    write_file(dir / "m2.json",
               R"({"texgraph_batch": 1, "jobs": [{"graph": "stone.json", "output": "o/{output}.png",
      "size": 16}]})");
    ASSERT_EQ(texgraph(dir, "batch m.json -q --report a.json").status, kExitOk);
    ASSERT_EQ(texgraph(dir, "batch m2.json -q --report b.json").status, kExitOk);
    auto r = texgraph(dir, "report merge a.json b.json -o all.json");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err,
                         "error: b.json: is a report of m2.json (1 jobs), a.json of m.json (4 jobs): reports "
                         "of one manifest only"))
        << r.err;
    ASSERT_EQ(texgraph(dir, "bake stone.json --size 16 -q -o p.png --report bake.json").status, kExitOk);
    r = texgraph(dir, "report merge a.json bake.json -o all.json");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "error: bake.json: not a report of texgraph batch")) << r.err;
    r = texgraph(dir, "report merge a.json -o a.json");
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, "error: a.json: is one of the reports")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "all.json"));
}

}  // namespace
}  // namespace texgraph
