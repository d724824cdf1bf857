#pragma once
// Shared by the subcommands: exit codes, loading graphs, printing diagnostics.

#include <unistd.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bake/bake_checks.hpp"  // memory_limit_text, same_path
#include "bake/bake_job.hpp"     // JobLog
#include "bake/bake_plan.hpp"    // replace_all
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

/// parse_memory_limit (lib/bake/bake_checks.hpp) of `--max-memory`, its error printed.
std::optional<size_t> parse_max_memory(const std::string& value);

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

/// A job's log (lib/bake/bake_job.hpp) on stderr: "texgraph: error: MESSAGE", diagnostics as
/// they are, "texgraph: note: MESSAGE" unless quiet, and a progress bar when stderr is a
/// terminal and not quiet.
class PrintingLog : public JobLog {
public:
    explicit PrintingLog(bool quiet) : m_quiet(quiet), m_bar(!quiet && isatty(STDERR_FILENO)) {}
    void error(const std::string& message) override;
    void diagnostic(const std::string& line) override;
    void note(const std::string& message) override;
    void progress(size_t done, size_t total) override;

private:
    bool m_quiet;
    ProgressBar m_bar;
};

}  // namespace texgraph::cli
