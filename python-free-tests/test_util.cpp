#include "test_util.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <random>

#include "nodes/nodes.hpp"

namespace texgraph::test {

std::unique_ptr<Program> compile_ok(const std::string& text) {
    Diagnostics diags("test.json");
    auto p = compile_text(text, "test.json", builtin_nodes(), diags);
    EXPECT_TRUE(p != nullptr) << diags.format();
    return p;
}

std::vector<float> eval_points(const Program& p, const std::vector<float>& x, const std::vector<float>& y,
                               const std::vector<float>& z, bool planar, int channel, size_t output) {
    EvalContext ctx(p);
    std::vector<float> out;
    for (size_t first = 0; first < x.size(); first += kMaxBlock) {
        Block b = ctx.block(x.data() + first, y.data() + first, z.data() + first,
                            std::min(kMaxBlock, x.size() - first));
        if (planar) {
            b.z_const = true;
            b.z_value = z[first];
        }
        const Value v = ctx.input(p.outputs().at(output).source, b);
        out.insert(out.end(), v.plane(channel), v.plane(channel) + b.n);
    }
    return out;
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

}  // namespace texgraph::test
