// The texgraph command's image and volume I/O module (cli/io_module.hpp), through the real
// binary: commands that read and write no image never load OpenImageIO or OpenVDB (the
// dynamic loader's own log, LD_DEBUG=libs, says which libraries a run loaded); a graph with
// an image node loads them when it is compiled; the module resolves every symbol it uses
// from the command; and a missing module is an error that names it.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

#ifdef TEXGRAPH_IO_MODULE

using test::contains;
using test::quote;

const fs::path kSource = test::source_dir();

struct Result {
    int status = -1;
    std::string out;  // stdout
    std::string err;  // stderr: the loader's log among the command's own messages
};

/// Runs `binary args` with the environment assignments `env` ("LD_DEBUG=libs").
Result run(const std::string& env, const std::string& binary, const std::string& args) {
    const fs::path err = fs::path(test::temp_dir()) / "stderr.txt";
    Result r;
    r.status = test::run_command(
        "(" + env + " " + quote(binary) + " " + args + " 2>" + quote(err.string()) + ")", &r.out);
    r.err = test::read_file(err);
    return r;
}

/// A graph that samples one of the test images with an image node.
fs::path image_graph() {
    const fs::path graph = fs::path(test::temp_dir()) / "photo.json";
    test::write_file(graph,
                     R"({"texgraph": 1, "nodes": {"photo": {"type": "image", "path": )" +
                         ("\"" + (kSource / "python-free-tests/data/images/rgb8.png").string() + "\"") +
                         R"(}}, "outputs": {"albedo": "photo"}})");
    return graph;
}

TEST(IoModule, CommandsThatWriteNoImageLoadNeitherOpenImageIONorOpenVdb) {
    const std::string graph = quote((kSource / "samples/marble.json").string());
    const std::string parameters = quote((kSource / "samples/parameters.json").string());
    const std::vector<std::string> commands = {"--help",
                                               "--version",
                                               "nodes",
                                               "nodes --json",
                                               "bake --help",
                                               "validate " + graph,
                                               "info " + parameters,
                                               "info " + graph + " --json"};
    for (const std::string& args : commands) {
        SCOPED_TRACE(args);
        const Result r = run("LD_DEBUG=libs", test::texgraph_binary(), args);
        EXPECT_EQ(r.status, 0) << r.err;
        // The log is there (so the checks below can fail), and names none of them.
        EXPECT_TRUE(contains(r.err, "calling init: ")) << r.err;
        EXPECT_FALSE(contains(r.err, "texgraph-io.so"));
        EXPECT_FALSE(contains(r.err, "libOpenImageIO"));
        EXPECT_FALSE(contains(r.err, "libopenvdb"));
    }
}

TEST(IoModule, GraphWithAnImageNodeLoadsItWhenValidated) {
    const Result r =
        run("LD_DEBUG=libs", test::texgraph_binary(), "validate " + quote(image_graph().string()));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "ok (1 nodes, 1 outputs")) << r.out;
    EXPECT_TRUE(contains(r.err, "texgraph-io.so"));
    EXPECT_TRUE(contains(r.err, "libOpenImageIO"));
}

TEST(IoModule, ResolvesEverySymbolItUsesWhenLoaded) {
    // LD_BIND_NOW: the loader resolves every symbol of the module (and of the command) as it
    // loads them, so a symbol the command does not export fails here, not in some later call.
    const std::string dir = test::temp_dir();
    const std::string bakes[] = {"bake " + quote((kSource / "samples/marble.json").string()) +
                                     " --size 32 -o " + quote(dir + "/m.png"),
                                 "bake " + quote((kSource / "samples/marble.json").string()) +
                                     " --size 32 --mips -o " + quote(dir + "/m.exr"),
                                 "bake " + quote((kSource / "samples/cloud_volume.json").string()) +
                                     " --size 8x8x8 -o " + quote(dir + "/c.vdb"),
                                 "validate " + quote(image_graph().string())};
    for (const std::string& args : bakes) {
        SCOPED_TRACE(args);
        const Result r = run("LD_BIND_NOW=1", test::texgraph_binary(), args);
        EXPECT_EQ(r.status, 0) << r.out << r.err;
    }
    EXPECT_TRUE(fs::exists(dir + "/m.png"));
    EXPECT_TRUE(fs::exists(dir + "/m.exr"));
    EXPECT_TRUE(fs::exists(dir + "/c.vdb"));
}

TEST(IoModule, MissingModuleIsAnErrorNamingIt) {
    // The binary alone, in a folder with no module beside it or in ../lib/texgraph/.
    const fs::path dir = fs::canonical(test::temp_dir());  // as /proc/self/exe names it
    fs::create_directories(dir / "bin");
    const fs::path binary = dir / "bin/texgraph";
    fs::copy_file(test::texgraph_binary(), binary);
    const std::string marble = quote((kSource / "samples/marble.json").string());

    Result r = run("", binary.string(), "validate " + marble);
    EXPECT_EQ(r.status, 0) << r.err;  // needs no module

    for (const std::string& args : {"validate " + quote(image_graph().string()),
                                    "bake " + marble + " --size 8 -o " + quote((dir / "m.png").string())}) {
        SCOPED_TRACE(args);
        r = run("", binary.string(), args);
        EXPECT_EQ(r.status, 1) << r.err;
        const std::string module = (dir / "lib/texgraph/texgraph-io.so").string();
        EXPECT_TRUE(contains(r.err, "texgraph: error: cannot load image I/O module " + module +
                                        ": cannot open shared object file"))
            << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "m.png"));
}

#else

TEST(IoModule, LinkedIn) { GTEST_SKIP() << "this build links OpenImageIO and OpenVDB into the command"; }

#endif

}  // namespace
}  // namespace texgraph
