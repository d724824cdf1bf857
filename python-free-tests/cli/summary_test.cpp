// What the writing commands say and record about what they wrote: the summary's last line
// names what the command did (baked, rendered, assembled), VDB summaries give small grids'
// memory in KiB, and every file records the graph as the bake was given it
// (`texgraph:graph`), 2D images, atlases and VDBs alike.

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::quote;

const fs::path kSamples = fs::path(test::source_dir()) / "samples";

struct Result {
    int status = -1;
    std::string output;
};

/// Runs `texgraph ARGS` in `dir` (the current folder when empty).
Result texgraph(const std::string& args, const fs::path& dir = {}) {
    Result r;
    const std::string cd = dir.empty() ? "" : "cd " + quote(dir.string()) + " && ";
    r.status = test::run_command(cd + quote(test::texgraph_binary()) + " " + args, &r.output);
    return r;
}

/// The last line of `text` (without its newline).
std::string last_line(const std::string& text) {
    const size_t end = text.find_last_not_of('\n');
    if (end == std::string::npos) return "";
    const size_t begin = text.rfind('\n', end);
    return text.substr(begin == std::string::npos ? 0 : begin + 1,
                       end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

TEST(CliSummary, TheTimeLineSaysWhatTheCommandDid) {
    const fs::path dir = test::temp_dir();
    const std::string marble = quote((kSamples / "marble.json").string());
    Result r =
        texgraph("bake " + marble + " --size 32 --output height -o " + quote((dir / "m.png").string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(std::regex_match(last_line(r.output), std::regex("baked in [0-9.e-]+ s"))) << r.output;

    r = texgraph("preview --mesh sphere --graph " + marble + " --solid --size 32x32 -o " +
                 quote((dir / "p.png").string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(std::regex_match(last_line(r.output), std::regex("rendered in [0-9.e-]+ s"))) << r.output;
    EXPECT_FALSE(contains(r.output, "baked in")) << r.output;

    for (const char* region : {"0,0,16,32", "16,0,32,32"}) {
        r = texgraph("bake " + marble + " --size 32 --output height -q --region " + region + " -o " +
                     quote((dir / (std::string("t") + region + ".exr")).string()));
        ASSERT_EQ(r.status, 0) << r.output;
    }
    r = texgraph("assemble " + quote((dir / "t0,0,16,32.exr").string()) + " " +
                 quote((dir / "t16,0,32,32.exr").string()) + " -o " + quote((dir / "whole.exr").string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(std::regex_match(last_line(r.output), std::regex("assembled in [0-9.e-]+ s"))) << r.output;
    EXPECT_FALSE(contains(r.output, "baked in")) << r.output;
}

TEST(CliSummary, VdbGridsBelowOneMebibyteAreCountedInKibibytes) {
    const fs::path dir = test::temp_dir();
    const Result r = texgraph("bake " + quote((kSamples / "cloud_volume.json").string()) +
                              " --size 16x16x16 -o " + quote((dir / "c.vdb").string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_FALSE(contains(r.output, " 0 MiB")) << r.output;
    std::smatch m;
    ASSERT_TRUE(
        std::regex_search(r.output, m, std::regex("'density' [0-9]+ active voxels, ([0-9]+) KiB in memory")))
        << r.output;
    EXPECT_GT(std::stoi(m[1]), 0);
    EXPECT_LT(std::stoi(m[1]), 1024);
}

TEST(CliSummary, EveryFileRecordsTheGraphPathAsGiven) {
    // Relative to the folder the bake runs in, with a folder in it: the bare file name would
    // not find the graph again.
    const fs::path dir = test::temp_dir();
    fs::create_directories(dir / "graphs");
    fs::copy_file(kSamples / "marble.json", dir / "graphs" / "marble.json");
    fs::copy_file(kSamples / "cloud_volume.json", dir / "graphs" / "cloud_volume.json");
    Result r = texgraph("bake graphs/marble.json --size 16 -q -o out/{output}.png", dir);
    ASSERT_EQ(r.status, 0) << r.output;
    r = texgraph("bake graphs/marble.json --size 16 -q --output height --mips -o out/m.exr", dir);
    ASSERT_EQ(r.status, 0) << r.output;
    r = texgraph("bake graphs/cloud_volume.json --size 8x8x4 -q -o out/atlas.png", dir);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* file : {"out/albedo.png", "out/height.png", "out/m.exr", "out/atlas.png"}) {
        SCOPED_TRACE(file);
        std::string error;
        const auto info = read_image_info((dir / file).string(), error);
        ASSERT_TRUE(info) << error;
        const auto it = info->texgraph.find("texgraph:graph");
        ASSERT_NE(it, info->texgraph.end());
        EXPECT_EQ(it->second,
                  std::string("graphs/") + (contains(file, "atlas") ? "cloud_volume" : "marble") + ".json");
    }
}

}  // namespace
}  // namespace texgraph
