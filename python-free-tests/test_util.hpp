#pragma once
// Helpers shared by the tests.

#include <memory>
#include <string>
#include <vector>

#include "graph/program.hpp"

namespace texgraph::test {

/// Compiles graph text against the built-in nodes; fails the current test (with the
/// diagnostics) if it does not compile.
std::unique_ptr<Program> compile_ok(const std::string& text);

/// Compiles and returns the diagnostics (for tests that expect errors).
Diagnostics compile_diags(const std::string& text, const std::string& path = "test.json");

/// Evaluates output `output` of a program at the given points, in blocks of kMaxBlock,
/// channel `channel` of it. With `planar`, every z must be equal and the blocks say so (as
/// a 2D bake's do), so nodes take their 2D paths. Point counts must be multiples of
/// noise::kBlockGranule (16).
std::vector<float> eval_points(const Program& p, const std::vector<float>& x, const std::vector<float>& y,
                               const std::vector<float>& z, bool planar = false, int channel = 0,
                               size_t output = 0);

/// A fresh empty directory under the system temp dir, unique per test.
std::string temp_dir();

/// Runs a shell command, returns its exit status; stdout+stderr go to *output.
int run_command(const std::string& command, std::string* output = nullptr);

}  // namespace texgraph::test
