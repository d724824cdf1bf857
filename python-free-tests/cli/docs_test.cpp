// The documentation stays true to the code: the generated node reference is current and
// every document the README and docs/ link to exists.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
const fs::path kRoot = test::source_dir();

std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(Docs, NodeReferenceIsGeneratedFromTheRegistry) {
    std::string out;
    ASSERT_EQ(test::run_command(std::string(test::texgraph_binary()) + " nodes --markdown 2>/dev/null", &out),
              0);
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

// The CLI reference is checked against the CLI's own definitions: every subcommand `texgraph
// --help` lists has a section "## texgraph NAME" in docs/cli.md, and every flag its --help
// lists appears in that section.
TEST(Docs, CliReferenceDocumentsEveryCommandAndFlag) {
    const std::string doc = read(kRoot / "docs" / "cli.md");
    std::string top;
    ASSERT_EQ(test::run_command(std::string(test::texgraph_binary()) + " --help 2>&1", &top), 0);
    const size_t subs = top.find("Subcommands:");
    ASSERT_NE(subs, std::string::npos) << top;
    std::istringstream lines(top.substr(subs));
    std::string line;
    std::getline(lines, line);
    size_t commands = 0;
    while (std::getline(lines, line)) {
        std::istringstream words(line);
        std::string name;
        if (!(words >> name)) continue;
        ++commands;
        SCOPED_TRACE(name);
        const size_t begin = doc.find("\n## texgraph " + name + "\n");
        ASSERT_NE(begin, std::string::npos) << "docs/cli.md has no section '## texgraph " << name << "'";
        const size_t end = doc.find("\n## ", begin + 1);
        const std::string section =
            doc.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
        std::string help;
        ASSERT_EQ(
            test::run_command(std::string(test::texgraph_binary()) + " " + name + " --help 2>&1", &help), 0);
        // A command of subcommands (texgraph report merge): their flags, in the same section.
        if (const size_t nested = help.find("Subcommands:"); nested != std::string::npos) {
            std::istringstream subs_lines(help.substr(nested));
            std::string sub_line;
            std::getline(subs_lines, sub_line);
            while (std::getline(subs_lines, sub_line)) {
                std::istringstream sub_words(sub_line);
                std::string sub;
                if (!(sub_words >> sub)) continue;
                EXPECT_NE(section.find("texgraph " + name + " " + sub), std::string::npos) << sub;
                std::string sub_help;
                ASSERT_EQ(test::run_command(
                              std::string(test::texgraph_binary()) + " " + name + " " + sub + " --help 2>&1",
                              &sub_help),
                          0);
                help += sub_help;
            }
        }
        size_t flags = 0;
        for (size_t p = help.find("--"); p != std::string::npos; p = help.find("--", p + 2)) {
            if (p > 0 && help[p - 1] != ' ' && help[p - 1] != ',') continue;  // inside a word
            size_t e = p + 2;
            while (e < help.size() && (std::isalnum(static_cast<unsigned char>(help[e])) || help[e] == '-'))
                ++e;
            const std::string flag = help.substr(p, e - p);
            if (flag == "--" || flag == "--help") continue;
            ++flags;
            bool found = false;
            for (size_t q = section.find(flag); q != std::string::npos && !found;
                 q = section.find(flag, q + 1)) {
                const char next = q + flag.size() < section.size() ? section[q + flag.size()] : ' ';
                found = !std::isalnum(static_cast<unsigned char>(next)) && next != '-';
            }
            EXPECT_TRUE(found) << "docs/cli.md's section on " << name << " does not document " << flag;
        }
        EXPECT_GT(flags, 0u);
    }
    EXPECT_GE(commands, 4u);
}

// Each section's usage block (the code blocks between "## texgraph NAME" and the flag table)
// names every option that `texgraph NAME --help` lists, so a flag is never in the table only.
TEST(Docs, CliUsageLinesNameEveryOption) {
    const std::string doc = read(kRoot / "docs" / "cli.md");
    for (const char* name : {"bake", "batch", "mip", "assemble", "validate", "info", "nodes", "preview"}) {
        SCOPED_TRACE(name);
        const size_t begin = doc.find(std::string("\n## texgraph ") + name + "\n");
        ASSERT_NE(begin, std::string::npos);
        const size_t end = std::min(doc.find("\n|", begin), doc.find("\n## ", begin + 1));
        std::string usage;
        for (size_t p = doc.find("```\n", begin); p != std::string::npos && p < end;) {
            const size_t e = doc.find("\n```", p + 4);
            if (e == std::string::npos) break;
            usage += doc.substr(p + 4, e - p - 4) + "\n";
            p = doc.find("```\n", e + 4);
        }
        EXPECT_NE(usage.find(std::string("texgraph ") + name), std::string::npos) << "no usage block";
        std::string help;
        ASSERT_EQ(
            test::run_command(std::string(test::texgraph_binary()) + " " + name + " --help 2>&1", &help), 0);
        // Options are the lines of --help that start with a flag, indented by two spaces:
        // "  -o,--output-path TEXT ..." (a description that does not fit goes on the next line).
        const size_t options_at = help.find("Options:");
        ASSERT_NE(options_at, std::string::npos) << help;
        std::istringstream lines(help.substr(options_at));
        std::string line;
        size_t options = 0;
        while (std::getline(lines, line)) {
            const size_t first = line.find_first_not_of(' ');
            if (first != 2 || line[first] != '-') continue;
            // "-o,--output-path": the option is named in the usage by any of its names.
            const std::string names = line.substr(first, line.find(' ', first) - first);
            if (names == "-h,--help") continue;
            ++options;
            bool found = false;
            for (size_t p = 0; p < names.size() && !found;) {
                const size_t comma = std::min(names.find(',', p), names.size());
                const std::string flag = names.substr(p, comma - p);
                p = comma + 1;
                for (size_t q = usage.find(flag); q != std::string::npos && !found;
                     q = usage.find(flag, q + 1)) {
                    const char before = q > 0 ? usage[q - 1] : ' ';
                    const char after = q + flag.size() < usage.size() ? usage[q + flag.size()] : ' ';
                    found = before != '-' && !std::isalnum(static_cast<unsigned char>(after)) && after != '-';
                }
            }
            EXPECT_TRUE(found) << "docs/cli.md's usage lines for " << name << " lack " << names;
        }
        EXPECT_GT(options, 0u) << help;
    }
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
