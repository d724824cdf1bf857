#include "bake/bake_checks.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

namespace texgraph {

size_t physical_memory() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<size_t>(pages) * static_cast<size_t>(page) : size_t{8} << 30;
}

std::optional<size_t> parse_memory_limit(const std::string& value, std::string& error) {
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
        error = "--max-memory: expected a size such as 512M, 4G or 1073741824, got '" + value + "'";
        return std::nullopt;
    }
    size_t bytes = std::stoull(value.substr(0, digits));
    for (size_t k = 0; k < power; ++k) bytes *= 1024;
    if (bytes == 0) {
        error = "--max-memory: must be more than 0, got '" + value + "'";
        return std::nullopt;
    }
    return bytes;
}

std::string memory_limit_text(size_t limit) {
    return "more than --max-memory allows (" + std::to_string(limit >> 20) +
           " MiB; the default is half of this machine's memory)";
}

namespace {

template <class T, class Parse>
bool parse_choice(const std::string& flag, const std::string& value, Parse parse, const char* choices,
                  std::optional<T>& out, std::string& error) {
    out.reset();
    if (value.empty()) return true;
    out = parse(value);
    if (out) return true;
    error = flag + ": expected " + choices + ", got '" + value + "'";
    return false;
}

}  // namespace

bool parse_bit_depth_setting(const std::string& value, std::optional<BitDepth>& out, std::string& error) {
    return parse_choice("--bit-depth", value, parse_bit_depth, "8, 16, half or float", out, error);
}

bool parse_mip_filter_setting(const std::string& flag, const std::string& value,
                              std::optional<MipFilter>& out, std::string& error) {
    return parse_choice(flag, value, parse_mip_filter, "box, triangle, kaiser or lanczos3", out, error);
}

bool parse_wrap_setting(const std::string& value, std::optional<WrapMode>& out, std::string& error) {
    return parse_choice("--wrap", value, parse_wrap_mode, "repeat, clamp or mirror", out, error);
}

bool parse_dds_format_setting(const std::string& value, std::optional<DdsFormat>& out, std::string& error) {
    return parse_choice(
        "--dds-format", value, parse_dds_format,
        "rgba8, rgba8_srgb, rgba16f, r16, bc1, bc1_srgb, bc3, bc3_srgb, bc4, bc5, bc7 or bc7_srgb", out,
        error);
}

bool same_path(const std::string& a, const std::string& b) {
    namespace fs = std::filesystem;
    // Two existing names of one file (a symbolic or hard link) are the same file too.
    std::error_code ec;
    if (fs::equivalent(a, b, ec) && !ec) return true;
    return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
}

std::string overwrite_error(const std::string& output, const std::string& graph, const Program& program) {
    if (same_path(output, graph)) return output + ": refusing to overwrite the graph file";
    for (const auto& f : program.input_files())
        if (same_path(output, f.path))
            return output + ": refusing to overwrite a file the graph reads (node '" + f.node + "')";
    return "";
}

bool create_parent_folder(const std::string& path, std::string& error) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (!ec) return true;
    error = parent.string() + ": cannot create the output folder: " + ec.message();
    return false;
}

std::optional<OutputSelection> select_outputs(const Program& program, const std::vector<std::string>& names,
                                              const std::string& output_path, bool all_in_one_file,
                                              const std::string& example, std::string& error) {
    OutputSelection s;
    for (const auto& name : names) {
        const ProgramOutput* o = program.output(name);
        if (!o) {
            std::string all;
            for (const auto& p : program.outputs()) all += (all.empty() ? "" : ", ") + p.name;
            error = "--output: the graph has no output '" + name + "' (it has: " + all + ")";
            return std::nullopt;
        }
        if (std::find(s.outputs.begin(), s.outputs.end(), o) == s.outputs.end()) s.outputs.push_back(o);
    }
    const bool placeholder = output_path.find("{output}") != std::string::npos;
    if (s.outputs.size() > 1 && !placeholder && !all_in_one_file) {
        error = "--output names " + std::to_string(s.outputs.size()) +
                " outputs but -o has no {output} to tell their files apart (e.g. -o " + example + ")";
        return std::nullopt;
    }
    if (!s.outputs.empty()) return s;
    if (placeholder || all_in_one_file || program.outputs().size() == 1) {
        for (const auto& o : program.outputs()) s.outputs.push_back(&o);
        return s;
    }
    // One file and several outputs: the first output is the graph's main one.
    s.outputs.push_back(&program.outputs().front());
    std::string others;
    for (size_t k = 1; k < program.outputs().size(); ++k)
        others += (others.empty() ? "'" : ", '") + program.outputs()[k].name + "'";
    s.note = "baking the first output '" + s.outputs[0]->name + "' only; put {output} in -o (e.g. -o " +
             example + ") to bake " + others + " too";
    return s;
}

}  // namespace texgraph
