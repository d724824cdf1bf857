#include "common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bake/bake_fields.hpp"
#include "file/read_file.hpp"
#include "graph/subgraph.hpp"
#include "nodes/nodes.hpp"

namespace texgraph::cli {

size_t physical_memory() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<size_t>(pages) * static_cast<size_t>(page) : size_t{8} << 30;
}

std::optional<size_t> parse_max_memory(const std::string& value) {
    if (value.empty()) return physical_memory() / 2;
    size_t digits = 0;
    while (digits < value.size() && std::isdigit(static_cast<unsigned char>(value[digits]))) ++digits;
    std::string unit = value.substr(digits);
    for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();  // "GB", "GiB" -> "G", "Gi"
    if (unit.size() > 1 && unit.back() == 'I') unit.pop_back();
    const std::string units = "KMGT";
    const size_t power = unit.empty() ? 0 : units.find(unit) + 1;
    if (digits == 0 || digits > 12 || (unit.size() > 1) || (!unit.empty() && power == 0)) {
        print_error("--max-memory: expected a size such as 512M, 4G or 1073741824, got '" + value + "'");
        return std::nullopt;
    }
    size_t bytes = std::stoull(value.substr(0, digits));
    for (size_t k = 0; k < power; ++k) bytes *= 1024;
    if (bytes == 0) {
        print_error("--max-memory: must be more than 0, got '" + value + "'");
        return std::nullopt;
    }
    return bytes;
}

bool check_not_an_input(const std::string& output, const std::string& graph, const Program& program) {
    if (same_path(output, graph)) {
        print_error(output + ": refusing to overwrite the graph file");
        return false;
    }
    for (const auto& f : program.input_files())
        if (same_path(output, f.path)) {
            print_error(output + ": refusing to overwrite a file the graph reads (node '" + f.node + "')");
            return false;
        }
    return true;
}

std::string memory_limit_text(size_t limit) {
    return "more than --max-memory allows (" + std::to_string(limit >> 20) +
           " MiB; the default is half of this machine's memory)";
}

bool same_path(const std::string& a, const std::string& b) {
    namespace fs = std::filesystem;
    // Two existing names of one file (a symbolic or hard link) are the same file too.
    std::error_code ec;
    if (fs::equivalent(a, b, ec) && !ec) return true;
    return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
}

std::optional<std::vector<const ProgramOutput*>> select_outputs(const Program& program,
                                                                const std::vector<std::string>& names,
                                                                const std::string& output_path,
                                                                bool all_in_one_file, bool quiet,
                                                                const std::string& example) {
    std::vector<const ProgramOutput*> selected;
    for (const auto& name : names) {
        const ProgramOutput* o = program.output(name);
        if (!o) {
            std::string all;
            for (const auto& p : program.outputs()) all += (all.empty() ? "" : ", ") + p.name;
            print_error("--output: the graph has no output '" + name + "' (it has: " + all + ")");
            return std::nullopt;
        }
        if (std::find(selected.begin(), selected.end(), o) == selected.end()) selected.push_back(o);
    }
    const bool placeholder = output_path.find("{output}") != std::string::npos;
    if (selected.size() > 1 && !placeholder && !all_in_one_file) {
        print_error("--output names " + std::to_string(selected.size()) +
                    " outputs but -o has no {output} to tell their files apart (e.g. -o " + example + ")");
        return std::nullopt;
    }
    if (!selected.empty()) return selected;
    if (placeholder || all_in_one_file || program.outputs().size() == 1) {
        for (const auto& o : program.outputs()) selected.push_back(&o);
        return selected;
    }
    // One file and several outputs: the first output is the graph's main one.
    selected.push_back(&program.outputs().front());
    std::string others;
    for (size_t k = 1; k < program.outputs().size(); ++k)
        others += (others.empty() ? "'" : ", '") + program.outputs()[k].name + "'";
    if (!quiet)
        std::cerr << "texgraph: note: baking the first output '" << selected[0]->name
                  << "' only; put {output} in -o (e.g. -o " << example << ") to bake " << others << " too\n";
    return selected;
}

namespace {

template <class T, class Parse>
bool parse_choice(const std::string& flag, const std::string& value, Parse parse, const char* choices,
                  std::optional<T>& out) {
    out.reset();
    if (value.empty()) return true;
    out = parse(value);
    if (out) return true;
    print_error(flag + ": expected " + choices + ", got '" + value + "'");
    return false;
}

}  // namespace

bool parse_bit_depth_flag(const std::string& value, std::optional<BitDepth>& out) {
    return parse_choice("--bit-depth", value, parse_bit_depth, "8, 16, half or float", out);
}

bool parse_mip_filter_flag(const std::string& flag, const std::string& value, std::optional<MipFilter>& out) {
    return parse_choice(flag, value, parse_mip_filter, "box, triangle, kaiser or lanczos3", out);
}

bool parse_wrap_flag(const std::string& value, std::optional<WrapMode>& out) {
    return parse_choice("--wrap", value, parse_wrap_mode, "repeat, clamp or mirror", out);
}

bool parse_dds_format_flag(const std::string& value, std::optional<DdsFormat>& out) {
    return parse_choice("--dds-format", value, parse_dds_format,
                        "rgba8, rgba8_srgb, rgba16f, r16, bc1, bc1_srgb, bc3, bc3_srgb, bc4 or bc5", out);
}

bool create_parent_folder(const std::string& path) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (!ec) return true;
    print_error(parent.string() + ": cannot create the output folder: " + ec.message());
    return false;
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
    std::vector<ParameterOverride> out;
    for (const auto& v : values) {
        const size_t eq = v.find('=');
        if (eq == std::string::npos || eq == 0) {
            print_error("--set: expected NAME=VALUE (e.g. --set roughness=0.4), got '" + v + "'");
            return std::nullopt;
        }
        out.push_back({v.substr(0, eq), v.substr(eq + 1)});
    }
    return out;
}

bool read_graph_file(const std::string& path, std::string& text, std::string& error) {
    FileReadFailure failure;
    auto bytes = read_file(path, kMaxGraphFileBytes, failure);
    if (bytes) {
        text = std::move(*bytes);
        return true;
    }
    using Kind = FileReadFailure::Kind;
    switch (failure.kind) {
        case Kind::Missing:
            error = path + ": cannot open the graph file: no such file";
            break;
        case Kind::NotRegular:
            error = path + ": not a regular file";
            break;
        case Kind::TooLarge:
            error = path + ": graph files are at most 16 MiB";
            break;
        case Kind::CannotOpen:
            error = path + ": cannot open the graph file" +
                    (failure.open_errno == EACCES ? ": permission denied" : "");
            break;
        case Kind::SizeUnknown:
        case Kind::CannotRead:
            error = path + ": cannot read the graph file";
            break;
    }
    return false;
}

CompileOptions cli_compile_options(const std::vector<ParameterOverride>& overrides) {
    CompileOptions options;
    options.overrides = overrides;
    options.overrides_origin = "--set";
    return options;
}

std::unique_ptr<Program> load_graph(const std::string& path, bool print_warnings,
                                    const std::vector<ParameterOverride>& overrides) {
    std::string text, error;
    if (!read_graph_file(path, text, error)) {
        print_error(error);
        return nullptr;
    }
    Diagnostics diags(path);
    auto program = compile_text(text, path, builtin_nodes(), diags, cli_compile_options(overrides));
    for (const auto& d : diags.items())
        if (d.severity == Severity::Error || print_warnings) std::cerr << diags.format(d) << "\n";
    if (!program && !diags.has_errors()) print_error(path + ": the graph did not compile");
    return program;
}

}  // namespace texgraph::cli
