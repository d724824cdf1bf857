#include "graph/subgraph.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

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
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    if (in) text << in.rdbuf();
    if (!in || in.bad()) {
        error = "cannot read it";
        return std::nullopt;
    }
    JsonError err;
    auto root = parse_json(text.str(), err);
    if (!root) {
        error = path + ":" + std::to_string(err.loc.line) + ":" + std::to_string(err.loc.column) + ": " +
                err.message;
        return std::nullopt;
    }
    return root;
}

}  // namespace texgraph
