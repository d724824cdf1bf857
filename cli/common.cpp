#include "common.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "nodes/nodes.hpp"

namespace texgraph::cli {

size_t physical_memory() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<size_t>(pages) * static_cast<size_t>(page) : size_t{8} << 30;
}

bool same_path(const std::string& a, const std::string& b) {
    namespace fs = std::filesystem;
    return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
}

void print_error(const std::string& message) { std::cerr << "texgraph: error: " << message << "\n"; }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
        s.replace(p, from.size(), to);
    return s;
}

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

std::unique_ptr<Program> load_graph(const std::string& path, bool print_warnings) {
    constexpr std::uintmax_t kMaxGraphBytes = std::uintmax_t{16} << 20;
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) {
        print_error(path + ": cannot open the graph file: no such file");
        return nullptr;
    }
    if (!std::filesystem::is_regular_file(status)) {
        print_error(path + ": not a regular file");
        return nullptr;
    }
    if (std::filesystem::file_size(path, ec) > kMaxGraphBytes) {
        print_error(path + ": graph files are at most 16 MiB");
        return nullptr;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        print_error(path + ": cannot open the graph file");
        return nullptr;
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        print_error(path + ": cannot read the graph file");
        return nullptr;
    }
    Diagnostics diags(path);
    auto program = compile_text(text.str(), path, builtin_nodes(), diags);
    for (const auto& d : diags.items())
        if (d.severity == Severity::Error || print_warnings) std::cerr << diags.format(d) << "\n";
    if (!program && !diags.has_errors()) print_error(path + ": the graph did not compile");
    return program;
}

}  // namespace texgraph::cli
