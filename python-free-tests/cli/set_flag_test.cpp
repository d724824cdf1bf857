// `--set NAME=VALUE` on `texgraph bake` and `texgraph validate`, and the sub-graph sample,
// through the real binary: overrides reach the bake, bad ones exit 2 and write nothing.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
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

const fs::path kSourceDir = test::source_dir();

struct Run {
    int status = -1;
    std::string output;  // stdout and stderr
};

Run texgraph(const std::string& args) {
    Run r;
    r.status = test::run_command(quote(test::texgraph_binary()) + " " + args, &r.output);
    return r;
}

void write(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

using test::identical;
using test::read_ok;

const char* const kGraph = R"({"texgraph": 1,
  "parameters": {"freq": {"type": "float", "default": 4, "min": 1, "max": 16}},
  "nodes": {"n": {"type": "perlin", "frequency": "$freq"}},
  "outputs": {"height": "n"}})";

TEST(CliSet, BakeUsesTheValuesGiven) {
    const fs::path dir = test::temp_dir();
    write(dir / "g.json", kGraph);
    write(dir / "literal.json", R"({"texgraph": 1, "seed": 9,
  "nodes": {"n": {"type": "perlin", "frequency": 8}}, "outputs": {"height": "n"}})");
    const auto set =
        texgraph("bake " + quote((dir / "g.json").string()) + " --size 32 -q -o " +
                 quote((dir / "set.exr").string()) + " --set freq=8 --set seed=9 --bit-depth float");
    ASSERT_EQ(set.status, 0) << set.output;
    const auto lit = texgraph("bake " + quote((dir / "literal.json").string()) + " --size 32 -q -o " +
                              quote((dir / "literal.exr").string()) + " --bit-depth float");
    ASSERT_EQ(lit.status, 0) << lit.output;
    EXPECT_TRUE(identical(read_ok(dir / "set.exr"), read_ok(dir / "literal.exr")));
}

TEST(CliSet, BadValuesExitTwoAndWriteNothing) {
    const fs::path dir = test::temp_dir();
    const std::string graph = (dir / "g.json").string();
    write(graph, kGraph);
    const fs::path out = dir / "out";
    struct Case {
        std::string flags;
        std::string message;
    };
    const std::vector<Case> cases = {
        {"--set freq", "texgraph: error: --set: expected NAME=VALUE (e.g. --set roughness=0.4), got 'freq'"},
        {"--set frq=2", graph + ": error: --set frq=2: the graph has no parameter 'frq' (did you mean "
                                "'freq'?); it has freq (and "
                                "seed=N sets the graph seed)"},
        {"--set freq=20",
         graph + ": error: --set freq=20: parameter 'freq' must be a number in [1, 16], got 20"},
        {"--set freq=high",
         graph + ": error: --set freq=high: parameter 'freq' must be a number in [1, 16], got 'high'"},
        {"--set seed=x",
         graph + ": error: --set seed=x: the graph seed must be an integer in [0, 2147483647], got 'x'"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.flags);
        const auto r = texgraph("bake " + quote(graph) + " --size 16 -o " + quote((out / "h.png").string()) +
                                " " + c.flags);
        EXPECT_EQ(r.status, 2) << r.output;
        EXPECT_TRUE(contains(r.output, c.message)) << r.output;
        EXPECT_FALSE(fs::exists(out)) << "a failed bake wrote files";
    }
    // validate takes --set too, for every file it checks.
    const auto v = texgraph("validate " + quote(graph) + " --set freq=20");
    EXPECT_EQ(v.status, 2) << v.output;
    EXPECT_TRUE(
        contains(v.output, graph + ": error: --set freq=20: parameter 'freq' must be a number in [1, 16]"))
        << v.output;
    const auto ok = texgraph("validate " + quote(graph) + " --set freq=16");
    EXPECT_EQ(ok.status, 0) << ok.output;
}

TEST(CliSet, SubGraphSampleBakesAndRefusesToOverwriteItsSubGraph) {
    const fs::path dir = test::temp_dir();
    const fs::path samples = kSourceDir / "samples" / "subgraphs";
    const auto r = texgraph("bake " + quote((samples / "patchwork.json").string()) + " --size 32 -q -o " +
                            quote((dir / "{output}.png").string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(read_ok(dir / "albedo.png").channels(), 3);
    EXPECT_EQ(read_ok(dir / "height.png").channels(), 1);
    // The sub-graph file is one of the bake's inputs: writing over it is refused.
    fs::copy_file(samples / "stone.json", dir / "part.png");
    write(dir / "uses.json", R"({"texgraph": 1, "nodes": {"s": {"type": "graph", "path": "part.png"}},
  "outputs": {"h": "s:height"}})");
    const auto over = texgraph("bake " + quote((dir / "uses.json").string()) + " --size 8 -q -o " +
                               quote((dir / "part.png").string()));
    EXPECT_EQ(over.status, 2) << over.output;
    EXPECT_TRUE(contains(over.output, "refusing to overwrite a file the graph reads (node 's')"))
        << over.output;
}

}  // namespace
}  // namespace texgraph
