#pragma once
// Shared by the subcommands: exit codes, loading graphs, printing diagnostics.

#include <memory>
#include <string>

#include "graph/program.hpp"

namespace texgraph::cli {

/// Exit codes: 0 success, 1 failure while running, 2 bad usage or bad input.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

/// Reads and compiles a graph file, printing every diagnostic to stderr. Returns null (after
/// printing) when the file cannot be read or has errors.
std::unique_ptr<Program> load_graph(const std::string& path, bool print_warnings = true);

/// Prints "texgraph: error: message" to stderr.
void print_error(const std::string& message);

/// Bytes of physical memory (8 GiB when the system does not say).
size_t physical_memory();
/// The most memory one run may plan to use: half the machine's memory.
inline size_t memory_budget() { return physical_memory() / 2; }

/// Whether two paths name the same file (after making them absolute and normal).
bool same_path(const std::string& a, const std::string& b);

}  // namespace texgraph::cli
