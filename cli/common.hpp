#pragma once
// Shared by the subcommands: exit codes, loading graphs, printing diagnostics.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bake/bake_plan.hpp"  // replace_all
#include "graph/program.hpp"
#include "image/image_io.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph::cli {

/// Exit codes: 0 success, 1 failure while running, 2 bad usage or bad input.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

/// Reads and compiles a graph file with the parameter values `overrides` (--set), printing
/// every diagnostic to stderr. Returns null (after printing) when the file cannot be read or
/// has errors.
std::unique_ptr<Program> load_graph(const std::string& path, bool print_warnings = true,
                                    const std::vector<ParameterOverride>& overrides = {});

/// Reads a graph file (a regular file of at most 16 MiB) into `text`. False with `error`
/// set ("PATH: cannot open the graph file: no such file", ...) otherwise.
bool read_graph_file(const std::string& path, std::string& text, std::string& error);

/// The options load_graph() compiles with: `overrides`, named "--set" in messages.
CompileOptions cli_compile_options(const std::vector<ParameterOverride>& overrides);

/// The values of --set flags, "NAME=VALUE" each. nullopt after printing an error for one
/// without '=' or a name.
std::optional<std::vector<ParameterOverride>> parse_set_flags(const std::vector<std::string>& values);

/// The help text of --set, shared by bake and validate.
extern const char* const kSetFlagHelp;

/// The outputs a bake writes: those named by --output (each once, in the order given), or
/// every output when -o has {output} or `all_in_one_file` (a VDB file of grids), or else the
/// graph's first output, with a note naming the others (unless `quiet`). `example` is an
/// output path with {output} for the messages. nullopt after printing an error.
std::optional<std::vector<const ProgramOutput*>> select_outputs(const Program& program,
                                                                const std::vector<std::string>& names,
                                                                const std::string& output_path,
                                                                bool all_in_one_file, bool quiet,
                                                                const std::string& example);

/// Flag values shared by several commands. An empty value leaves `out` empty (the flag was
/// not given); a value that is not one of the choices prints
/// "FLAG: expected CHOICES, got 'VALUE'" and returns false.
bool parse_bit_depth_flag(const std::string& value, std::optional<BitDepth>& out);
bool parse_mip_filter_flag(const std::string& flag, const std::string& value, std::optional<MipFilter>& out);
bool parse_wrap_flag(const std::string& value, std::optional<WrapMode>& out);
bool parse_dds_format_flag(const std::string& value, std::optional<DdsFormat>& out);

/// Creates the folder `path` goes in, when it has one. False after printing an error.
bool create_parent_folder(const std::string& path);

/// The end of a bake: renames every written file into place, then (unless `quiet`) prints
/// the summary lines and the time ("VERB in 0.4 s": "baked", "rendered", "assembled").
/// Returns the exit code.
int commit_and_report(WriteTransaction& files, const std::vector<std::string>& summary, double seconds,
                      bool quiet, const char* verb = "baked");

/// Prints "texgraph: error: message" to stderr.
void print_error(const std::string& message);

/// Bytes of RAM of this machine (8 GiB when it cannot be told).
size_t physical_memory();
/// The most memory one run may plan to use: `--max-memory` (a number of bytes with an
/// optional K, M, G or T suffix, powers of 1024: "512M", "4G"), or when it is empty half of
/// the machine's memory. nullopt after printing an error for a value that is not a size.
std::optional<size_t> parse_max_memory(const std::string& value);
/// "more than --max-memory allows (N MiB, half of this machine's memory by default)".
std::string memory_limit_text(size_t limit);

/// Whether two paths name the same file: one existing file (links followed), or the same
/// path after making both absolute and normal.
bool same_path(const std::string& a, const std::string& b);

/// False (after printing an error) when `output` would overwrite the graph file or a file
/// one of its nodes reads.
bool check_not_an_input(const std::string& output, const std::string& graph, const Program& program);

/// A progress bar on stderr, "[####    ]  42%", redrawn when the percentage changes.
class ProgressBar {
public:
    explicit ProgressBar(bool enabled) : m_enabled(enabled) {}
    void update(size_t done, size_t total);

private:
    bool m_enabled;
    int m_last = -1;
};

}  // namespace texgraph::cli
