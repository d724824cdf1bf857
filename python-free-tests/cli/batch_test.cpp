// texgraph batch end to end: manifest expansion (seed ranges, grids, defaults, tiles, in the
// documented order), located errors for bad manifests with nothing written, shard
// processes writing the files of one process bit for bit (and of plain `texgraph bake`),
// failed jobs among good ones, shared compiled graphs, and --report for 3D bakes.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::quote;
using test::read_file;
using test::write_file;

const fs::path kSourceDir = test::source_dir();
const fs::path kSamples = kSourceDir / "samples";
constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

struct CliResult {
    int status = -1;
    std::string out, err;
};

/// Runs `texgraph ARGS` (ARGS already quoted), capturing stdout and stderr apart.
CliResult texgraph(const std::string& args) {
    static std::atomic<int> counter{0};
    const fs::path out_file =
        fs::temp_directory_path() /
        ("texgraph-batch-stdout-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    CliResult r;
    r.status = test::run_command(
        "(" + quote(test::texgraph_binary()) + " " + args + " > " + quote(out_file.string()) + ")", &r.err);
    r.out = read_file(out_file);
    fs::remove(out_file);
    return r;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

/// Every regular file under `dir` (relative path -> bytes), except the names in `skip`.
std::map<std::string, std::string> files_under(const fs::path& dir,
                                               const std::vector<std::string>& skip = {}) {
    std::map<std::string, std::string> files;
    if (!fs::exists(dir)) return files;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        const std::string name = e.path().filename().string();
        if (std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
        files[fs::relative(e.path(), dir).string()] = read_file(e.path());
    }
    return files;
}

const std::string kStone = (kSamples / "parameters.json").string();
const std::string kMarble = (kSamples / "marble.json").string();
const std::string kCloud = (kSamples / "cloud_volume.json").string();
const std::string kStoneMaterial = (kSamples / "stone_material.json").string();

// --- Expansion ----------------------------------------------------------------------------

TEST(Batch, ExpandsSeedRangesAndGridsWithDefaultsInTheDocumentedOrder) {
    const fs::path dir = test::temp_dir();
    const std::string manifest =
        R"({
  "texgraph_batch": 1,
  "defaults": {"size": 32, "output": "o/{name}_{seed}_{grain}_{detail}.png", "set": {"stains": 0.5, "dark": [0.1, 0.2, 0.3]}},
  "jobs": [
    {"graph": ")" +
        kStone + R"(", "seed": {"from": 3, "to": 4}, "grid": {"grain": [4, 8.5], "detail": [2, 3]},
     "set": {"stains": 0.25}},
    {"graph": ")" +
        kStone + R"(", "name": "plain", "size": "16x8", "output": "o/plain.png", "bit_depth": 16}
  ]
})";
    write_file(dir / "m.json", manifest);
    const auto r = texgraph("batch " + quote((dir / "m.json").string()) + " --list");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    std::vector<std::string> expected;
    int k = 0;
    for (const char* seed : {"3", "4"})
        for (const char* grain : {"4", "8.5"})
            for (const char* detail : {"2", "3"})
                expected.push_back(
                    std::to_string(k++) + ": texgraph bake " + kStone +
                    " --size 32 --name parameters --set 'dark=[0.1,0.2,0.3]' --set detail=" + detail +
                    " --set grain=" + grain + " --set stains=0.25 --set seed=" + seed + " -o " +
                    (dir / "o").string() + "/parameters_" + seed + "_" + grain + "_" + detail + ".png");
    expected.push_back(
        "8: texgraph bake " + kStone +
        " --size 16x8 --name plain --set 'dark=[0.1,0.2,0.3]' --set stains=0.5 --bit-depth 16 -o " +
        (dir / "o" / "plain.png").string());
    EXPECT_EQ(lines_of(r.out), expected) << r.out;
    // --dry-run is the same list, and a shard lists its slice: jobs k with k % 3 == 1.
    EXPECT_EQ(texgraph("batch " + quote((dir / "m.json").string()) + " --dry-run").out, r.out);
    const auto shard = texgraph("batch " + quote((dir / "m.json").string()) + " --list --shard 1/3");
    ASSERT_EQ(shard.status, kExitOk) << shard.err;
    EXPECT_EQ(lines_of(shard.out), (std::vector<std::string>{expected[1], expected[4], expected[7]}));
    EXPECT_FALSE(fs::exists(dir / "o")) << "--list bakes nothing";
}

TEST(Batch, TilesExpandIntoRegionsRowByRow) {
    const fs::path dir = test::temp_dir();
    write_file(dir / "m.json", R"({"texgraph_batch": 1, "jobs": [
      {"graph": ")" + kMarble + R"(", "size": [100, 50], "tiles": [3, 2], "outputs": ["albedo"],
       "output": "t/{tile}_{tile_x}_{tile_y}.exr"}]})");
    const auto r = texgraph("batch " + quote((dir / "m.json").string()) + " --list");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    const auto lines = lines_of(r.out);
    ASSERT_EQ(lines.size(), 6u) << r.out;
    const char* regions[] = {"0,0,33,25",  "33,0,66,25",  "66,0,100,25",
                             "0,25,33,50", "33,25,66,50", "66,25,100,50"};
    for (int t = 0; t < 6; ++t) {
        SCOPED_TRACE(t);
        EXPECT_TRUE(contains(lines[t], "--region " + std::string(regions[t]))) << lines[t];
        EXPECT_TRUE(contains(lines[t], "/t/" + std::to_string(t) + "_" + std::to_string(t % 3) + "_" +
                                           std::to_string(t / 3) + ".exr"))
            << lines[t];
    }
}

TEST(Batch, TheSampleManifestExpandsIntoItsDescribedJobs) {
    const auto r = texgraph("batch " + quote((kSamples / "batch" / "variants.json").string()) + " --list");
    ASSERT_EQ(r.status, kExitOk) << r.err;
    const auto lines = lines_of(r.out);
    ASSERT_EQ(lines.size(), 17u) << r.out;  // 4 seeds x 3 grains, 2x2 tiles, one volume
    for (const auto& l : lines) EXPECT_TRUE(contains(l, (kSamples / "batch" / "out").string())) << l;
    EXPECT_TRUE(contains(lines[16], "--size 32x32x32")) << lines[16];
}

// --- Bad manifests ------------------------------------------------------------------------

TEST(Batch, BadManifestsAreLocatedAndWriteNothing) {
    struct Case {
        std::string name, text, needle, message;
        int occurrence = 0;
    };
    const std::string g = "\"graph\": \"" + kStone + "\"";
    const std::vector<Case> cases = {
        {"syntax", "{\"texgraph_batch\": 1, \"jobs\": [}", "}", ""},
        {"version", "{\"jobs\": [{" + g + ", \"output\": \"a.png\"}]}", "{", "missing \"texgraph_batch\": 1"},
        {"unknown field",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"seeds\": 3, \"output\": \"a.png\"}]}", "\"seeds\"",
         "jobs[0]: unknown field 'seeds' (did you mean 'seed'?)"},
        {"no output", "{\"texgraph_batch\": 1, \"jobs\": [{" + g + "}]}", "{",
         "jobs[0]: missing field 'output'", 1},
        {"seed range",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g +
             ", \"seed\": {\"from\": 5, \"to\": 2}, \"output\": \"a{seed}.png\"}]}",
         "2}", "jobs[0]: field 'seed': \"to\" must be at least \"from\" (5), got 2"},
        {"size", "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"size\": \"12x\", \"output\": \"a.png\"}]}",
         "\"12x\"", "jobs[0]: field 'size' must be W, WxH or WxHxD"},
        {"placeholder", "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"output\": \"a{seeed}.png\"}]}",
         "\"a{seeed}", "jobs[0]: field 'output' has an unknown placeholder {seeed}"},
        {"seed placeholder", "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"output\": \"a{seed}.png\"}]}",
         "\"a{seed}", "jobs[0]: field 'output' has {seed} but the job has no \"seed\""},
        {"same output",
         "{\"texgraph_batch\": 1, \"defaults\": {\"output\": \"a.png\"}, \"jobs\": [{" + g +
             ", \"seed\": 1}, {" + g + ", \"seed\": 2}]}",
         "{", "jobs[1]: expanded job 1 writes", 3},
        {"same output in a range",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g +
             ", \"seed\": {\"from\": 1, \"to\": 3}, \"output\": \"{output}.png\"}]}",
         "{", "jobs[0]: expanded job 1 writes", 1},
        {"too many seeds",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g +
             ", \"seed\": {\"from\": 1, \"to\": 200000}, \"output\": \"{seed}.png\"}]}",
         "{\"from\"",
         "jobs[0]: field 'seed' expands into 200000 jobs, more than the 100000 a manifest may have"},
        {"too many in a grid",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"grid\": {\"grain\": [" +
             [] {
                 std::string v;
                 for (int i = 0; i < 400; ++i) v += (i ? "," : "") + std::to_string(1 + i * 0.05);
                 return v;
             }() +
             "], \"detail\": [1,2,3,4,5,6,7,8], \"stains\": [" +
             [] {
                 std::string v;
                 for (int i = 0; i < 40; ++i) v += (i ? "," : "") + std::to_string(i / 40.0);
                 return v;
             }() +
             "]}, \"output\": \"{grain}{detail}{stains}.png\"}]}",
         "{", "jobs[0]: expands into more than 100000 jobs", 1},
        {"seed in set",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"set\": {\"seed\": 4}, \"output\": \"a.png\"}]}",
         "\"seed\"", "jobs[0]: field 'set': the graph seed is the job's \"seed\" field"},
        {"bit depth",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"bit_depth\": 12, \"output\": \"a.png\"}]}", "12",
         "jobs[0]: field 'bit_depth' must be one of 8, 16, half, float, got 12"},
        {"volume field",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"vdb_half\": true, \"output\": \"a.png\"}]}",
         "true", "jobs[0]: field 'vdb_half' applies to 3D bakes"},
        {"defaults",
         "{\"texgraph_batch\": 1, \"defaults\": {\"szie\": 4}, \"jobs\": [{" + g +
             ", \"output\": \"a.png\"}]}",
         "\"szie\"", "defaults: unknown field 'szie' (did you mean 'size'?)"},
        {"unknown parameter",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"set\": {\"grian\": 3}, \"output\": \"a.png\"}]}",
         "\"grian\"",
         "jobs[0]: field 'set': the graph " + kStone +
             " has no parameter 'grian' (did you mean 'grain'?) (it has: grain, "
             "detail, light, dark, stain, stain_mode, stains)"},
        {"parameter out of range",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g +
             ", \"grid\": {\"grain\": [4, 100]}, \"output\": \"a{grain}.png\"}]}",
         "100", "jobs[0]: field 'grid': parameter 'grain' must be a number in [1, 32], got 100"},
        {"node with outputs",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g +
             ", \"outputs\": [\"albedo\"], \"node\": \"base\", \"output\": \"a.png\"}]}",
         "\"base\"", "jobs[0]: field 'node' bakes one node; the job takes no \"outputs\""},
        {"node not text",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"node\": 3, \"output\": \"a.png\"}]}", "3,",
         "jobs[0]: field 'node' must be a string, got 3"},
        {"grid value",
         "{\"texgraph_batch\": 1, \"jobs\": [{" + g + ", \"grid\": {\"grain\": 4}, \"output\": \"a.png\"}]}",
         "4}", "jobs[0]: field 'grid': parameter 'grain' must be a non-empty array of values, got 4"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.name);
        const fs::path dir = test::temp_dir();
        write_file(dir / "m.json", c.text);
        const auto r = texgraph("batch " + quote((dir / "m.json").string()) + " --report " +
                                quote((dir / "report.json").string()));
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_TRUE(contains(r.err, (dir / "m.json").string() + ":" +
                                        test::at(c.text, c.needle, c.occurrence) + ": error: " + c.message))
            << r.err;
        EXPECT_EQ(files_under(dir, {"m.json"}).size(), 0u) << "nothing is written";
    }
}

// A job with "node" writes that node's result: {output} is the node's id, so it shares a
// folder with the graph's own outputs, and the same file twice is still refused.
TEST(Batch, NodeJobsAreComparedByTheNodesFile) {
    const std::string g = "\"graph\": \"" + kStone + "\"";
    const fs::path dir = test::temp_dir();
    write_file(dir / "ok.json", "{\"texgraph_batch\": 1, \"defaults\": {\"size\": 16}, \"jobs\": [{" + g +
                                    ", \"node\": \"base\", \"output\": \"out/{output}.png\"}, {" + g +
                                    ", \"output\": \"out/{output}.png\"}]}");
    const auto ok = texgraph("batch " + quote((dir / "ok.json").string()) + " -q");
    ASSERT_EQ(ok.status, 0) << ok.err;
    EXPECT_TRUE(fs::exists(dir / "out" / "base.png"));
    EXPECT_TRUE(fs::exists(dir / "out" / "albedo.png"));
    const std::string twice = "{\"texgraph_batch\": 1, \"jobs\": [{" + g +
                              ", \"node\": \"base\", \"output\": \"out/{output}.png\"}, {" + g +
                              ", \"output\": \"out/base.png\"}]}";
    write_file(dir / "twice.json", twice);
    const auto bad = texgraph("batch " + quote((dir / "twice.json").string()));
    EXPECT_EQ(bad.status, kExitBadInput) << bad.err;
    EXPECT_TRUE(contains(bad.err, "jobs[1]: expanded job 1 writes")) << bad.err;
}

// Under an export profile the paths compared are the files the profile writes: materials of
// different names share a folder, the same name twice or a plain output of one of those
// names is refused before anything is baked.
TEST(Batch, ProfileJobsAreComparedByTheFilesTheProfileWrites) {
    const std::string m = "\"graph\": \"" + kStoneMaterial + "\", \"size\": 32";
    const fs::path dir = test::temp_dir();
    write_file(dir / "m.json",
               "{\"texgraph_batch\": 1, \"defaults\": {\"profile\": \"unreal\", \"output\": "
               "\"out/\"}, \"jobs\": [{" +
                   m + ", \"name\": \"rock\"}, {" + m + ", \"name\": \"moss\"}, {" + m +
                   ", \"name\": \"sand\", \"profile\": \"godot\", \"output\": \"out/{output}.tga\"}]}");
    const auto ok = texgraph("batch --quiet " + quote((dir / "m.json").string()));
    ASSERT_EQ(ok.status, kExitOk) << ok.err;
    for (const char* f : {"T_rock_BC.png", "T_rock_N.png", "T_moss_BC.png", "T_moss_ORM.png",
                          "sand_albedo.tga", "sand_orm.tga"})
        EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;

    struct Case {
        std::string name, jobs, message;
    };
    const std::string unreal = m + ", \"profile\": \"unreal\"";
    const std::vector<Case> cases = {
        {"same name", "{" + unreal + ", \"name\": \"rock\"}, {" + unreal + ", \"name\": \"rock\"}",
         "jobs[1]: expanded job 1 writes " + (dir / "bad/T_rock_BC.png").string() +
             ", as expanded job 0 (jobs[0]) does"},
        {"a plain output of a profile's file name",
         "{" + unreal + ", \"name\": \"rock\"}, {\"graph\": \"" + kStone +
             "\", \"outputs\": [\"albedo\"], \"output\": \"bad/T_rock_N.png\"}",
         "jobs[1]: expanded job 1 writes " + (dir / "bad/T_rock_N.png").string() +
             ", as expanded job 0 (jobs[0]) does"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string text =
            "{\"texgraph_batch\": 1, \"defaults\": {\"output\": \"bad/\"}, \"jobs\": [" + c.jobs + "]}";
        write_file(dir / "bad.json", text);
        const auto r = texgraph("batch " + quote((dir / "bad.json").string()));
        EXPECT_EQ(r.status, kExitBadInput) << r.err;
        EXPECT_TRUE(contains(r.err, c.message)) << r.err;
        EXPECT_FALSE(fs::exists(dir / "bad")) << "nothing is written";
    }
}

TEST(Batch, BadShardsAndMissingManifestsAreUsageErrors) {
    const fs::path dir = test::temp_dir();
    write_file(dir / "m.json",
               "{\"texgraph_batch\": 1, \"jobs\": [{\"graph\": \"" + kStone + "\", \"output\": \"a.png\"}]}");
    for (const char* shard : {"4/4", "1", "-1/2", "0/0", "a/b", "1/2/3"}) {
        SCOPED_TRACE(shard);
        const auto r = texgraph("batch " + quote((dir / "m.json").string()) + " --shard " + shard);
        EXPECT_EQ(r.status, kExitBadInput);
        EXPECT_TRUE(contains(r.err, "error: --shard: expected i/N with 0 <= i < N")) << r.err;
    }
    const auto r = texgraph("batch " + quote((dir / "nope.json").string()));
    EXPECT_EQ(r.status, kExitBadInput);
    EXPECT_TRUE(contains(r.err, (dir / "nope.json").string() + ": cannot open the manifest: no such file"))
        << r.err;
    EXPECT_EQ(files_under(dir, {"m.json"}).size(), 0u);
}

// --- Shards and bit-identical outputs -----------------------------------------------------

/// 2D seeds x grid (PNG), 2x2 tiles (EXR), a 3D atlas: 9 jobs.
std::string shard_manifest() {
    return R"({
  "texgraph_batch": 1,
  "defaults": {"size": 48, "output": "out/{name}_{seed}_{grain}_{output}.png"},
  "jobs": [
    {"graph": ")" +
           kStone + R"(", "seed": {"from": 1, "to": 2}, "grid": {"grain": [3, 9]}},
    {"graph": ")" +
           kMarble + R"(", "size": 64, "tiles": 2, "outputs": ["albedo"], "bit_depth": "half",
     "output": "out/marble/tile{tile}.exr"},
    {"graph": ")" +
           kCloud + R"(", "size": "8x8x4", "output": "out/cloud.png"}
  ]
})";
}

TEST(Batch, ShardProcessesWriteTheFilesOfOneProcessAndOfPlainBakes) {
    const fs::path one = test::temp_dir() + "/one", sharded = test::temp_dir() + "/sharded",
                   plain = test::temp_dir() + "/plain";
    for (const auto& d : {one, sharded, plain}) write_file(d / "m.json", shard_manifest());

    const auto r = texgraph("batch " + quote((one / "m.json").string()) + " --quiet --report " +
                            quote((one / "report.json").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    const auto reference = files_under(one / "out");
    ASSERT_EQ(reference.size(), 2u * 2 * 2 + 4 + 2) << "stone: 4 jobs x 2 outputs, 4 tiles, atlas + sidecar";

    // N separate processes at once, as GNU parallel or a job array starts them
    // (samples/batch/parallel.sh: seq 0 N-1 | parallel texgraph batch M --shard {}/N).
    constexpr int kShards = 4;
    std::string loop;
    for (int i = 0; i < kShards; ++i)
        loop += quote(test::texgraph_binary()) + " batch " + quote((sharded / "m.json").string()) +
                " --shard " + std::to_string(i) + "/" + std::to_string(kShards) + " --quiet --report " +
                quote((sharded / ("report." + std::to_string(i) + ".json")).string()) + " & ";
    ASSERT_EQ(test::run_command("(" + loop + "wait)"), 0);
    const auto shards = files_under(sharded / "out");
    EXPECT_EQ(shards.size(), reference.size());
    for (const auto& [path, bytes] : reference) {
        SCOPED_TRACE(path);
        ASSERT_EQ(shards.count(path), 1u);
        EXPECT_TRUE(shards.at(path) == bytes) << "not bit-identical";
    }
    // Each shard's report lists its slice: jobs k with k % N == i, all ok.
    std::vector<int> seen;
    for (int i = 0; i < kShards; ++i) {
        const auto rep =
            nlohmann::json::parse(read_file(sharded / ("report." + std::to_string(i) + ".json")));
        EXPECT_EQ(rep["batch"]["shard"], std::to_string(i) + "/" + std::to_string(kShards));
        EXPECT_EQ(rep["batch"]["jobs_in_manifest"], 9);
        for (const auto& j : rep["jobs"]) {
            EXPECT_EQ(j["job"].get<int>() % kShards, i);
            EXPECT_EQ(j["status"], "ok");
            seen.push_back(j["job"].get<int>());
        }
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8}));

    // The listed commands are plain texgraph bakes of the same jobs: the same bytes again.
    const auto list = texgraph("batch " + quote((plain / "m.json").string()) + " --list");
    ASSERT_EQ(list.status, kExitOk) << list.err;
    const auto commands = lines_of(list.out);
    ASSERT_EQ(commands.size(), 9u);
    for (const auto& line : commands) {
        const std::string cmd = line.substr(line.find(": texgraph ") + 11);
        std::string out;
        ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " " + cmd + " -q", &out), 0)
            << cmd << "\n"
            << out;
    }
    const auto baked = files_under(plain / "out");
    EXPECT_EQ(baked.size(), reference.size());
    for (const auto& [path, bytes] : reference) {
        SCOPED_TRACE(path);
        ASSERT_EQ(baked.count(path), 1u);
        EXPECT_TRUE(baked.at(path) == bytes) << "not bit-identical to texgraph bake";
    }

    // The tiles assemble into the image a one-piece bake makes, pixel for pixel.
    std::string out;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " assemble " +
                                    quote((one / "out/marble").string()) + "/tile*.exr -q -o " +
                                    quote((one / "whole.exr").string()),
                                &out),
              0)
        << out;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " bake " + quote(kMarble) +
                                    " --size 64 --output albedo --bit-depth half -q -o " +
                                    quote((one / "ref.exr").string()),
                                &out),
              0)
        << out;
    std::string error;
    const auto whole = read_image((one / "whole.exr").string(), error);
    const auto ref = read_image((one / "ref.exr").string(), error);
    ASSERT_TRUE(whole && ref) << error;
    ASSERT_EQ(whole->size(), ref->size());
    EXPECT_TRUE(std::equal(whole->data(), whole->data() + whole->size(), ref->data()));
}

// --- Failures and reports -----------------------------------------------------------------

TEST(Batch, AFailedJobDoesNotStopTheOthers) {
    const fs::path dir = test::temp_dir();
    write_file(dir / "m.json", R"({
  "texgraph_batch": 1,
  "defaults": {"size": 16, "graph": ")" +
                                   kStone + R"("},
  "jobs": [
    {"output": "out/a.png", "outputs": ["albedo"]},
    {"graph": "missing.json", "output": "out/b.png"},
    {"grid": {"grain": [4]}, "output": "out/c{grain}.png", "outputs": ["height"]},
    {"output": "out/e.png", "outputs": ["height"], "bit_depth": "float"},
    {"output": "out/d.png", "outputs": ["height"], "seed": 7}
  ]
})");
    const auto r = texgraph("batch " + quote((dir / "m.json").string()) + " --report " +
                            quote((dir / "report.json").string()));
    EXPECT_EQ(r.status, kExitFailure) << r.err;
    EXPECT_TRUE(contains(r.err, "error: 2 of 5 jobs failed (jobs 1, 3)")) << r.err;
    EXPECT_TRUE(fs::exists(dir / "out/a.png"));
    EXPECT_TRUE(fs::exists(dir / "out/c4.png"));
    EXPECT_TRUE(fs::exists(dir / "out/d.png"));
    EXPECT_FALSE(fs::exists(dir / "out/b.png"));
    EXPECT_FALSE(fs::exists(dir / "out/e.png"));

    const auto rep = nlohmann::json::parse(read_file(dir / "report.json"));
    EXPECT_EQ(rep["texgraph_report"], 1);
    EXPECT_EQ(rep["batch"]["jobs"], 5);
    EXPECT_EQ(rep["batch"]["ok"], 3);
    EXPECT_EQ(rep["batch"]["failed"], 2);
    EXPECT_EQ(rep["batch"]["exit_code"], kExitFailure);
    const auto& jobs = rep["jobs"];
    ASSERT_EQ(jobs.size(), 5u);
    const char* status[] = {"ok", "failed", "ok", "failed", "ok"};
    for (int k = 0; k < 5; ++k) {
        SCOPED_TRACE(k);
        EXPECT_EQ(jobs[k]["job"], k);
        EXPECT_EQ(jobs[k]["status"], status[k]);
        EXPECT_EQ(jobs[k]["exit_code"], std::string(status[k]) == "ok" ? kExitOk : kExitBadInput);
        EXPECT_EQ(jobs[k]["files"].size(), std::string(status[k]) == "ok" ? 1u : 0u);
    }
    EXPECT_EQ(jobs[1]["graph"], (dir / "missing.json").string());
    ASSERT_EQ(jobs[1]["errors"].size(), 1u);
    EXPECT_EQ(jobs[1]["errors"][0], "texgraph: error: " + (dir / "missing.json").string() +
                                        ": cannot open the graph file: no such file");
    EXPECT_EQ(jobs[2]["parameters"]["grain"], 4);
    ASSERT_EQ(jobs[3]["errors"].size(), 1u);
    EXPECT_EQ(jobs[3]["errors"][0],
              "texgraph: error: " + (dir / "out/e.png").string() + ": PNG cannot store --bit-depth float");
    // The good jobs' records are those of bake --report, plus the job's expansion.
    const auto& d = jobs[4];
    EXPECT_EQ(d["seed"], 7);
    EXPECT_EQ(d["manifest_job"], 4);
    EXPECT_EQ(d["width"], 16);
    EXPECT_EQ(d["files"][0]["path"], (dir / "out/d.png").string());
    EXPECT_EQ(d["files"][0]["bytes"], fs::file_size(dir / "out/d.png"));
    EXPECT_EQ(d["files"][0]["format"], "PNG");
    EXPECT_EQ(d["files"][0]["color_space"], "linear");
}

TEST(Batch, SharesParsedFilesAndCompiledPrograms) {
    const fs::path dir = test::temp_dir();
    // 3 x 2 tiles of one parameter set, then two grid values x 2 tiles: 10 bakes, one file
    // parsed, 3 programs compiled (one per parameter set), 7 reused.
    write_file(dir / "m.json",
               R"({"texgraph_batch": 1, "defaults": {"graph": ")" + kStone + R"(", "size": 32},
      "jobs": [
        {"tiles": [3, 2], "output": "a/{tile}_{output}.png"},
        {"tiles": [2, 1], "grid": {"grain": [5, 7]}, "output": "b/{grain}_{tile}_{output}.png"}
      ]})");
    const auto r = texgraph("batch " + quote((dir / "m.json").string()) + " -q --report " +
                            quote((dir / "r.json").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    const auto rep = nlohmann::json::parse(read_file(dir / "r.json"));
    EXPECT_EQ(rep["batch"]["jobs"], 10);
    EXPECT_EQ(rep["batch"]["graphs"]["files_parsed"], 1);
    EXPECT_EQ(rep["batch"]["graphs"]["programs_compiled"], 3);
    EXPECT_EQ(rep["batch"]["graphs"]["programs_reused"], 7);
    EXPECT_EQ(files_under(dir / "a").size(), 12u);
    EXPECT_EQ(files_under(dir / "b").size(), 8u);
}

TEST(BakeReport, VolumeBakesWriteTheirReport) {
    const fs::path dir = test::temp_dir();
    const auto r =
        texgraph("bake " + quote(kCloud) + " --size 8x8x4 -q -o " + quote((dir / "c.vdb").string()) +
                 " --report " + quote((dir / "r.json").string()));
    ASSERT_EQ(r.status, kExitOk) << r.err;
    const auto rep = nlohmann::json::parse(read_file(dir / "r.json"));
    ASSERT_EQ(rep["jobs"].size(), 1u);
    const auto& job = rep["jobs"][0];
    EXPECT_EQ(job["status"], "ok");
    EXPECT_EQ(job["depth"], 4);
    ASSERT_EQ(job["files"].size(), 1u);
    const auto& f = job["files"][0];
    EXPECT_EQ(f["path"], (dir / "c.vdb").string());
    EXPECT_EQ(f["format"], "VDB");
    EXPECT_EQ(f["bytes"], fs::file_size(dir / "c.vdb"));
    EXPECT_EQ(f["width"], 8);
    EXPECT_EQ(f["depth"], 4);
    EXPECT_EQ(f["grids"][0]["grid"], "density");

    // An atlas lists the image and its sidecar; a failed 3D bake reports its error.
    const auto a =
        texgraph("bake " + quote(kCloud) + " --size 8x8x4 -q -o " + quote((dir / "c.png").string()) +
                 " --report " + quote((dir / "a.json").string()));
    ASSERT_EQ(a.status, kExitOk) << a.err;
    const auto arep = nlohmann::json::parse(read_file(dir / "a.json"));
    ASSERT_EQ(arep["jobs"][0]["files"].size(), 2u);
    EXPECT_EQ(arep["jobs"][0]["files"][0]["format"], "PNG");
    EXPECT_EQ(arep["jobs"][0]["files"][1]["format"], "JSON");
    EXPECT_EQ(arep["jobs"][0]["files"][1]["bytes"], fs::file_size(dir / "c.png.json"));
    const auto bad =
        texgraph("bake " + quote(kCloud) + " --size 8x8x4 --vdb-compression lz4 -q -o " +
                 quote((dir / "d.vdb").string()) + " --report " + quote((dir / "b.json").string()));
    EXPECT_EQ(bad.status, kExitBadInput);
    const auto brep = nlohmann::json::parse(read_file(dir / "b.json"));
    EXPECT_EQ(brep["jobs"][0]["status"], "failed");
    EXPECT_EQ(brep["jobs"][0]["files"].size(), 0u);
    EXPECT_EQ(brep["jobs"][0]["errors"].size(), 1u);
    EXPECT_FALSE(fs::exists(dir / "d.vdb"));
}

}  // namespace
}  // namespace texgraph
