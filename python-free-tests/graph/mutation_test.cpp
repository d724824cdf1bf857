// A bounded, deterministic mutation fuzz of the parser and compiler: every sample graph with
// bytes flipped, deleted and duplicated must compile or be rejected with diagnostics, never
// crash (the sanitizer build runs this too); what compiles must evaluate a block.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

std::string mutate(std::string s, std::mt19937& rng) {
    static const char kBytes[] = "{}[],:\"0123456789.-e \n\\abz";
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !s.empty(); ++e) {
        const size_t at = rng() % s.size();
        switch (rng() % 4) {
            case 0:
                s[at] = kBytes[rng() % (sizeof kBytes - 1)];
                break;  // replace
            case 1:
                s.erase(at, 1 + rng() % 8);
                break;  // delete
            case 2:
                s.insert(at, s.substr(at, 1 + rng() % 16));
                break;  // duplicate
            default:
                s.insert(at, 1, static_cast<char>(rng() % 256));
                break;  // any byte
        }
    }
    return s;
}

TEST(GraphMutation, MutatedSamplesCompileOrFailCleanly) {
    std::vector<std::string> samples;
    for (const auto& e : fs::directory_iterator(fs::path(test::source_dir()) / "samples")) {
        if (e.path().extension() != ".json") continue;
        std::ifstream in(e.path(), std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        samples.push_back(text.str());
    }
    ASSERT_FALSE(samples.empty());
    std::mt19937 rng(20261214);
    int compiled = 0, rejected = 0;
    for (int i = 0; i < 10000; ++i) {
        const std::string text = mutate(samples[i % samples.size()], rng);
        Diagnostics diags("mutated.json");
        auto program = compile_text(text, "mutated.json", builtin_nodes(), diags);
        if (!program) {
            ASSERT_TRUE(diags.has_errors()) << "rejected without an error:\n" << text;
            for (const auto& d : diags.items()) ASSERT_FALSE(d.message.empty());
            ++rejected;
            continue;
        }
        ++compiled;
        BakeOptions o;
        o.width = 8;
        o.height = 4;
        o.threads = 1;
        const auto images = bake_2d(*program, o);
        EXPECT_EQ(images.size(), program->outputs().size());
    }
    // Both outcomes occur, or the mutations are not exercising anything.
    EXPECT_GT(compiled, 10);
    EXPECT_GT(rejected, 100);
}

}  // namespace
}  // namespace texgraph
