#include "test_util.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <random>

#include "gl_decoder.hpp"
#include "nodes/nodes.hpp"

namespace texgraph::test {

const std::string& source_dir() {
    static const std::string dir = TEXGRAPH_SOURCE_DIR;
    return dir;
}

const std::string& texgraph_binary() {
    static const std::string path = TEXGRAPH_BINARY;
    return path;
}

const std::string& gl_decode_binary() {
    static const std::string path = TEXGRAPH_GL_DECODE;
    return path;
}

std::unique_ptr<Program> compile_ok(const std::string& text) {
    Diagnostics diags("test.json");
    auto p = compile_text(text, "test.json", builtin_nodes(), diags);
    EXPECT_TRUE(p != nullptr) << diags.format();
    return p;
}

std::vector<std::vector<float>> eval_channels(const Program& p, const Points& pts, bool planar,
                                              size_t output) {
    EvalContext ctx(p);
    const ProgramOutput& out_spec = p.outputs().at(output);
    std::vector<std::vector<float>> out(channel_count(out_spec.type));
    std::vector<float> x, y, z;
    for (size_t first = 0; first < pts.size(); first += kMaxBlock) {
        const size_t n = std::min(kMaxBlock, pts.size() - first);
        const size_t padded = (n + noise::kBlockGranule - 1) / noise::kBlockGranule * noise::kBlockGranule;
        x.assign(pts.x.begin() + first, pts.x.begin() + first + n);
        y.assign(pts.y.begin() + first, pts.y.begin() + first + n);
        z.assign(pts.z.begin() + first, pts.z.begin() + first + n);
        x.resize(padded, x.back());
        y.resize(padded, y.back());
        z.resize(padded, z.back());
        Block b = ctx.block(x.data(), y.data(), z.data(), padded);
        if (planar) {
            b.z_const = true;
            b.z_value = z[0];
        }
        const Value v = ctx.input(out_spec.source, b);
        for (size_t c = 0; c < out.size(); ++c)
            out[c].insert(out[c].end(), v.plane(static_cast<int>(c)), v.plane(static_cast<int>(c)) + n);
    }
    return out;
}

std::vector<float> eval_points(const Program& p, const std::vector<float>& x, const std::vector<float>& y,
                               const std::vector<float>& z, bool planar, int channel, size_t output) {
    return eval_channels(p, Points{x, y, z}, planar, output).at(static_cast<size_t>(channel));
}

Points random_points(size_t n, float lo, float hi, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(lo, hi);
    Points p;
    for (size_t i = 0; i < n; ++i) {
        p.x.push_back(d(rng));
        p.y.push_back(d(rng));
        p.z.push_back(d(rng));
    }
    return p;
}

Diagnostics compile_diags(const std::string& text, const std::string& path) {
    Diagnostics diags(path);
    compile_text(text, path, builtin_nodes(), diags);
    return diags;
}

namespace {
// Removes the directories temp_dir() made once all tests have run (kept on failure, for
// inspection).
class TempDirCleanup : public ::testing::Environment {
public:
    void TearDown() override {
        if (::testing::UnitTest::GetInstance()->Failed()) return;
        std::error_code ec;
        for (const auto& d : dirs()) std::filesystem::remove_all(d, ec);
    }
    static std::vector<std::filesystem::path>& dirs() {
        static std::vector<std::filesystem::path> d;
        return d;
    }
};
const auto* const g_cleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);
}  // namespace

std::string temp_dir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "texgraph";
    const auto dir = std::filesystem::temp_directory_path() / ("texgraph-test-" + std::to_string(::getpid()) +
                                                               "-" + std::to_string(counter++) + "-" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    TempDirCleanup::dirs().push_back(dir);
    return dir.string();
}

int run_command(const std::string& command, std::string* output) {
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return -1;
    std::array<char, 4096> buf{};
    std::string out;
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
    const int status = ::pclose(pipe);
    if (output) *output = out;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string at(const std::string& text, const std::string& needle, int occurrence) {
    size_t pos = text.find(needle);
    for (int i = 0; i < occurrence && pos != std::string::npos; ++i) pos = text.find(needle, pos + 1);
    if (pos == std::string::npos) {
        ADD_FAILURE() << "'" << needle << "' is not in the test text";
        return "?";
    }
    int line = 1, column = 1;
    for (size_t i = 0; i < pos; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace texgraph::test
