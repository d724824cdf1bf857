// A bake job through the library, as a program linking texgraph runs it: the files, the record
// and the messages, with no command in between (the CLI suites check the same jobs through
// `texgraph bake`).

#include "bake/bake_job.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "bake/mip_job.hpp"
#include "graph/subgraph.hpp"
#include "image/image_io.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

struct Collect : JobLog {
    std::vector<std::string> errors, diagnostics, notes;
    size_t progress_calls = 0;
    void error(const std::string& m) override { errors.push_back(m); }
    void diagnostic(const std::string& l) override { diagnostics.push_back(l); }
    void note(const std::string& m) override { notes.push_back(m); }
    void progress(size_t, size_t) override { ++progress_calls; }
};

std::string sample(const std::string& name) { return test::source_dir() + "/samples/" + name; }

TEST(BakeJob, WritesTheImageItBakesAndRecordsIt) {
    const std::string dir = test::temp_dir();
    BakeSettings s;
    s.graph = sample("marble.json");
    s.size = "48x32";
    s.output_path = dir + "/m.exr";
    s.bit_depth = "float";
    Collect log;
    ReportJson record;
    const JobResult r = bake_job(s, graph_file_source(), log, record);
    ASSERT_EQ(r.status, JobStatus::Ok) << (log.errors.empty() ? "" : log.errors[0]);
    EXPECT_TRUE(log.errors.empty());
    EXPECT_GT(log.progress_calls, 0u);
    ASSERT_EQ(r.summary.size(), 1u);
    EXPECT_EQ(r.summary[0].rfind("wrote " + s.output_path + " (48x32, ", 0), 0u) << r.summary[0];
    EXPECT_EQ(record["name"], "marble");
    EXPECT_EQ(record["width"], 48);
    EXPECT_EQ(record["height"], 32);
    ASSERT_EQ(record["files"].size(), 1u);
    EXPECT_EQ(record["files"][0]["path"], s.output_path);
    EXPECT_EQ(record["files"][0]["format"], "OpenEXR");

    // The file holds the in-memory bake's pixels, bit for bit (float EXR).
    std::string error;
    const auto file = read_image(s.output_path, error);
    ASSERT_TRUE(file) << error;
    Diagnostics diags(s.graph);
    std::string text;
    ASSERT_TRUE(read_graph_text(s.graph, text, error)) << error;
    const auto program = compile_text(text, s.graph, builtin_nodes(), diags);
    ASSERT_TRUE(program);
    BakeOptions o;
    o.width = 48;
    o.height = 32;
    o.outputs = {program->outputs()[0].name};
    const auto baked = bake_2d(*program, o);
    ASSERT_EQ(file->size(), baked[0].image.size());
    for (size_t k = 0; k < file->size(); ++k) ASSERT_EQ(file->data()[k], baked[0].image.data()[k]) << k;
}

TEST(BakeJob, ARefusedJobLogsWhyAndWritesNothing) {
    const std::string dir = test::temp_dir();
    BakeSettings s;
    s.graph = sample("marble.json");
    s.size = "32";
    s.output_path = dir + "/m.png";
    s.bit_depth = "12";
    Collect log;
    ReportJson record;
    const JobResult r = bake_job(s, graph_file_source(), log, record);
    EXPECT_EQ(r.status, JobStatus::BadInput);
    ASSERT_EQ(log.errors.size(), 1u);
    EXPECT_EQ(log.errors[0], "--bit-depth: expected 8, 16, half or float, got '12'");
    EXPECT_TRUE(fs::is_empty(dir));
    EXPECT_FALSE(record.contains("files"));
}

TEST(BakeJob, TheProgramComesFromTheSourceAfterTheChecksThatNeedNoGraph) {
    BakeSettings s;
    s.graph = "no-such-graph.json";
    s.size = "0";
    s.output_path = test::temp_dir() + "/m.png";
    int asked = 0;
    const ProgramSource counting = [&](const std::string&, const std::vector<ParameterOverride>&,
                                       JobLog&) -> std::shared_ptr<const Program> {
        ++asked;
        return nullptr;
    };
    Collect log;
    ReportJson record;
    EXPECT_EQ(bake_job(s, counting, log, record).status, JobStatus::BadInput);
    EXPECT_EQ(asked, 0);  // the size was refused first
    ASSERT_EQ(log.errors.size(), 1u);
    EXPECT_EQ(log.errors[0].rfind("--size: expected W, WxH or WxHxD", 0), 0u) << log.errors[0];

    s.size = "32";
    Collect missing;
    EXPECT_EQ(bake_job(s, graph_file_source(), missing, record).status, JobStatus::BadInput);
    ASSERT_EQ(missing.errors.size(), 1u);
    EXPECT_EQ(missing.errors[0], "no-such-graph.json: cannot open the graph file: no such file");
}

TEST(BakeJob, AVolumeJobWritesItsGrids) {
    const std::string dir = test::temp_dir();
    BakeSettings s;
    s.graph = sample("cloud_volume.json");
    s.size = "8x8x8";
    s.output_path = dir + "/c.vdb";
    Collect log;
    ReportJson record;
    const JobResult r = bake_job(s, graph_file_source(), log, record);
    ASSERT_EQ(r.status, JobStatus::Ok) << (log.errors.empty() ? "" : log.errors[0]);
    EXPECT_EQ(record["depth"], 8);
    ASSERT_EQ(record["files"].size(), 1u);
    EXPECT_EQ(record["files"][0]["format"], "VDB");
    EXPECT_TRUE(fs::is_regular_file(s.output_path));
}

TEST(MipJob, WritesAPyramidAndRefusesToOverwriteItsInput) {
    const std::string dir = test::temp_dir();
    BakeSettings s;
    s.graph = sample("marble.json");
    s.size = "32";
    s.output_path = dir + "/m.png";
    Collect log;
    ReportJson record;
    ASSERT_EQ(bake_job(s, graph_file_source(), log, record).status, JobStatus::Ok);

    MipSettings m;
    m.input = s.output_path;
    m.output = dir + "/m.dds";
    const JobResult r = mip_job(m, log);
    ASSERT_EQ(r.status, JobStatus::Ok) << (log.errors.empty() ? "" : log.errors[0]);
    ASSERT_EQ(r.summary.size(), 1u);
    EXPECT_EQ(r.summary[0], "wrote " + m.output + " (32x32, 6 levels, box, repeat)");

    m.output = m.input;
    Collect refused;
    EXPECT_EQ(mip_job(m, refused).status, JobStatus::BadInput);
    ASSERT_EQ(refused.errors.size(), 1u);
    EXPECT_EQ(refused.errors[0], m.input + ": refusing to overwrite the input image");
}

}  // namespace
}  // namespace texgraph
