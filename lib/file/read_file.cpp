#include "file/read_file.hpp"

#include <cerrno>
#include <filesystem>
#include <fstream>

namespace texgraph {

std::optional<std::string> read_file(const std::string& path, std::uintmax_t max_bytes,
                                     FileReadFailure& failure) {
    namespace fs = std::filesystem;
    using Kind = FileReadFailure::Kind;
    auto fail = [&](Kind kind) -> std::optional<std::string> {
        failure = {};
        failure.kind = kind;
        if (kind == Kind::Missing || kind == Kind::NotRegular || kind == Kind::SizeUnknown)
            (void)fs::file_size(path, failure.error);
        return std::nullopt;
    };
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) return fail(Kind::Missing);
    if (!fs::is_regular_file(status)) return fail(Kind::NotRegular);
    const auto size = fs::file_size(path, ec);
    if (ec) return fail(Kind::SizeUnknown);
    if (size > max_bytes) {
        fail(Kind::TooLarge);
        failure.size = size;
        return std::nullopt;
    }
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int open_errno = errno;
        fail(Kind::CannotOpen);
        failure.open_errno = open_errno;
        return std::nullopt;
    }
    // Read at most the limit and one byte more, whatever the size said.
    std::string text;
    char buffer[65536];
    while (text.size() <= max_bytes) {
        in.read(buffer, sizeof buffer);
        text.append(buffer, static_cast<size_t>(in.gcount()));
        if (!in) break;  // the end, or an error
    }
    if (in.bad()) return fail(Kind::CannotRead);
    if (text.size() > max_bytes) {
        fail(Kind::TooLarge);
        failure.size = text.size();
        return std::nullopt;
    }
    return text;
}

}  // namespace texgraph
