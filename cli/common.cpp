#include "common.hpp"

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bake/bake_checks.hpp"
#include "bake/bake_fields.hpp"
#include "bake/bake_job.hpp"
#include "file/read_file.hpp"
#include "graph/subgraph.hpp"
#include "nodes/nodes.hpp"

namespace texgraph::cli {

std::optional<size_t> parse_max_memory(const std::string& value) {
    std::string error;
    auto bytes = parse_memory_limit(value, error);
    if (!bytes) print_error(error);
    return bytes;
}

bool check_not_an_input(const std::string& output, const std::string& graph, const Program& program) {
    const std::string error = overwrite_error(output, graph, program);
    if (!error.empty()) print_error(error);
    return error.empty();
}

std::optional<std::vector<const ProgramOutput*>> select_outputs(const Program& program,
                                                                const std::vector<std::string>& names,
                                                                const std::string& output_path,
                                                                bool all_in_one_file, bool quiet,
                                                                const std::string& example) {
    std::string error;
    auto chosen = texgraph::select_outputs(program, names, output_path, all_in_one_file, example, error);
    if (!chosen) {
        print_error(error);
        return std::nullopt;
    }
    if (!chosen->note.empty() && !quiet) std::cerr << "texgraph: note: " << chosen->note << "\n";
    return std::move(chosen->outputs);
}

namespace {

/// A lib/bake/bake_checks.hpp check, its error printed.
template <class Check>
bool printed(Check check) {
    std::string error;
    if (check(error)) return true;
    print_error(error);
    return false;
}

}  // namespace

bool parse_bit_depth_flag(const std::string& value, std::optional<BitDepth>& out) {
    return printed([&](std::string& e) { return parse_bit_depth_setting(value, out, e); });
}

bool parse_mip_filter_flag(const std::string& flag, const std::string& value, std::optional<MipFilter>& out) {
    return printed([&](std::string& e) { return parse_mip_filter_setting(flag, value, out, e); });
}

bool parse_wrap_flag(const std::string& value, std::optional<WrapMode>& out) {
    return printed([&](std::string& e) { return parse_wrap_setting(value, out, e); });
}

bool parse_dds_format_flag(const std::string& value, std::optional<DdsFormat>& out) {
    return printed([&](std::string& e) { return parse_dds_format_setting(value, out, e); });
}

bool create_parent_folder(const std::string& path) {
    return printed([&](std::string& e) { return texgraph::create_parent_folder(path, e); });
}

int commit_and_report(WriteTransaction& files, const std::vector<std::string>& summary, double seconds,
                      bool quiet, const char* verb) {
    std::string error;
    if (!files.commit(error)) {
        print_error(error);
        return kExitFailure;
    }
    if (!quiet) {
        for (const auto& line : summary) std::cout << line << "\n";
        std::cout << verb << " in " << seconds << " s\n";
    }
    return kExitOk;
}

void print_error(const std::string& message) { std::cerr << "texgraph: error: " << message << "\n"; }

void ProgressBar::update(size_t done, size_t total) {
    if (!m_enabled || total == 0) return;
    const int percent = static_cast<int>(100 * done / total);
    if (percent == m_last) return;
    m_last = percent;
    constexpr int kWidth = 40;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "########################################",
                 kWidth - filled, "", percent);
    if (done == total) std::fputc('\n', stderr);
    std::fflush(stderr);
}

const char* const kSetFlagHelp = kSetFlagHelpText;

std::optional<std::vector<ParameterOverride>> parse_set_flags(const std::vector<std::string>& values) {
    std::string error;
    auto overrides = parse_set_values(values, error);
    if (!overrides) print_error(error);
    return overrides;
}

std::unique_ptr<Program> load_graph(const std::string& path, bool print_warnings,
                                    const std::vector<ParameterOverride>& overrides) {
    PrintingLog log(false);
    return compile_graph_file(path, overrides, print_warnings, log);
}

void PrintingLog::error(const std::string& message) { print_error(message); }

void PrintingLog::diagnostic(const std::string& line) { std::cerr << line << "\n"; }

void PrintingLog::note(const std::string& message) {
    if (!m_quiet) std::cerr << "texgraph: note: " << message << "\n";
}

void PrintingLog::progress(size_t done, size_t total) { m_bar.update(done, total); }

}  // namespace texgraph::cli
