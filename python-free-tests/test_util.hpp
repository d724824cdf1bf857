#pragma once
// Helpers shared by the tests.

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "graph/program.hpp"
#include "noise/perlin.hpp"

namespace texgraph::test {

/// The source tree (samples, test data) and the texgraph binary under test. CMake gives
/// their paths to test_util.cpp alone, so the other test files compile to the same bits in
/// any checkout and ccache shares them between clones in different folders.
const std::string& source_dir();
const std::string& texgraph_binary();

/// Compiles graph text against the built-in nodes; fails the current test (with the
/// diagnostics) if it does not compile.
std::unique_ptr<Program> compile_ok(const std::string& text);

/// Compiles and returns the diagnostics (for tests that expect errors).
Diagnostics compile_diags(const std::string& text, const std::string& path = "test.json");

/// Points in structure-of-arrays form.
struct Points {
    std::vector<float> x, y, z;
    void add(float px, float py = 0.0f, float pz = 0.0f) {
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
    }
    size_t size() const { return x.size(); }
};

/// "line:column" (1-based) of the `occurrence`-th (from 0) `needle` in `text`, as the
/// compiler's diagnostics print positions; a failure and "?" when it is not there.
std::string at(const std::string& text, const std::string& needle, int occurrence = 0);

/// n points uniform in [lo, hi)^3, the same for the same seed (std::mt19937).
Points random_points(size_t n, float lo, float hi, uint32_t seed);

/// Runs `f` once on every SIMD instruction set compiled in and usable on this CPU (forcing
/// the kernels onto it), then restores the automatic choice.
template <class F>
void for_each_simd_target(F f) {
    const auto targets = noise::simd_targets_available();
    ASSERT_FALSE(targets.empty());
    for (size_t t = 0; t < targets.size(); ++t) {
        noise::simd_force_target(static_cast<int>(t));
        SCOPED_TRACE(targets[t]);
        EXPECT_STREQ(noise::simd_target_active(), targets[t]);
        f();
    }
    noise::simd_force_target(-1);
}

/// Every channel plane of output `output` of a program at the points, evaluated in blocks
/// of up to kMaxBlock points, each padded to noise::kBlockGranule by repeating its last
/// point, as the bake does. With `planar` the blocks say that z is constant (as a 2D bake's
/// do, at the block's first z), so nodes take their 2D paths.
std::vector<std::vector<float>> eval_channels(const Program& p, const Points& pts, bool planar = false,
                                              size_t output = 0);

/// Channel `channel` of output `output` at the points given as x, y, z (see eval_channels).
std::vector<float> eval_points(const Program& p, const std::vector<float>& x, const std::vector<float>& y,
                               const std::vector<float>& z, bool planar = false, int channel = 0,
                               size_t output = 0);

/// A fresh empty directory under the system temp dir, unique per test.
std::string temp_dir();

/// Runs a shell command, returns its exit status; stdout+stderr go to *output.
int run_command(const std::string& command, std::string* output = nullptr);

}  // namespace texgraph::test
