// The documentation stays true to the code: the generated node reference is current and
// every document the README and docs/ link to exists.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
const fs::path kRoot = TEXGRAPH_SOURCE_DIR;

std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(Docs, NodeReferenceIsGeneratedFromTheRegistry) {
    std::string out;
    ASSERT_EQ(test::run_command(std::string(TEXGRAPH_BINARY) + " nodes --markdown 2>/dev/null", &out), 0);
    EXPECT_TRUE(out == read(kRoot / "docs" / "nodes.md"))
        << "docs/nodes.md is stale: regenerate it with build/texgraph nodes --markdown > docs/nodes.md";
}

TEST(Docs, EveryRelativeLinkPointsAtAFile) {
    std::vector<fs::path> docs = {kRoot / "README.md"};
    for (const auto& e : fs::directory_iterator(kRoot / "docs"))
        if (e.path().extension() == ".md") docs.push_back(e.path());
    size_t checked = 0;
    for (const auto& doc : docs) {
        const std::string text = read(doc);
        // Markdown links "](target)" or "](target#anchor)"; skip URLs and bare anchors.
        for (size_t p = text.find("]("); p != std::string::npos; p = text.find("](", p + 2)) {
            const size_t end = text.find_first_of(")#", p + 2);
            if (end == std::string::npos) break;
            const std::string target = text.substr(p + 2, end - p - 2);
            if (target.empty() || target.find(':') != std::string::npos ||
                target.find(' ') != std::string::npos)
                continue;
            EXPECT_TRUE(fs::exists(doc.parent_path() / target))
                << doc.filename() << " links to missing " << target;
            ++checked;
        }
    }
    EXPECT_GT(checked, 5u);
}

TEST(Docs, EverySampleHasAGalleryPicture) {
    for (const auto& e : fs::directory_iterator(kRoot / "samples")) {
        if (e.path().extension() != ".json") continue;
        const fs::path picture = kRoot / "docs" / "gallery" / (e.path().stem().string() + ".png");
        EXPECT_TRUE(fs::exists(picture)) << "run docs/make_gallery.sh: no " << picture;
    }
}

}  // namespace
}  // namespace texgraph
