#include "graph/subgraph.hpp"

#include <filesystem>
#include <fstream>

namespace texgraph {

std::optional<JsonValue> read_graph_file(const std::string& path, std::string& error) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) {
        error = "no such file";
        return std::nullopt;
    }
    if (!fs::is_regular_file(status)) {
        error = "not a regular file";
        return std::nullopt;
    }
    const auto size = fs::file_size(path, ec);
    if (ec || size > kMaxGraphFileBytes) {
        error = ec ? "cannot read it: " + ec.message() : "larger than 16 MiB";
        return std::nullopt;
    }
    // Read at most the limit and one byte more, whatever the size said: files such as those
    // in /proc report 0 and hold more.
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = "cannot read it";
        return std::nullopt;
    }
    std::string text;
    char buffer[65536];
    while (text.size() <= kMaxGraphFileBytes) {
        in.read(buffer, sizeof buffer);
        text.append(buffer, static_cast<size_t>(in.gcount()));
        if (!in) break;  // the end, or an error
    }
    if (in.bad()) {
        error = "cannot read it";
        return std::nullopt;
    }
    if (text.size() > kMaxGraphFileBytes) {
        error = "larger than 16 MiB";
        return std::nullopt;
    }
    JsonError err;
    auto root = parse_json(text, err);
    if (!root) {
        error = path + ":" + std::to_string(err.loc.line) + ":" + std::to_string(err.loc.column) + ": " +
                err.message;
        return std::nullopt;
    }
    return root;
}

}  // namespace texgraph
