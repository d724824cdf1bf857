#pragma once
// Helpers shared by the tests.

#include <memory>
#include <string>

#include "graph/program.hpp"

namespace texgraph::test {

/// Compiles graph text against the built-in nodes; fails the current test (with the
/// diagnostics) if it does not compile.
std::unique_ptr<Program> compile_ok(const std::string& text);

/// Compiles and returns the diagnostics (for tests that expect errors).
Diagnostics compile_diags(const std::string& text, const std::string& path = "test.json");

/// A fresh empty directory under the system temp dir, unique per test.
std::string temp_dir();

/// Runs a shell command, returns its exit status; stdout+stderr go to *output.
int run_command(const std::string& command, std::string* output = nullptr);

}  // namespace texgraph::test
