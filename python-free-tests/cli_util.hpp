#pragma once
// Helpers of the tests that run the texgraph command line: shell quoting and whole-file
// reads and writes. A header of its own, so that changing it recompiles only those tests.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "image/image_io.hpp"

namespace texgraph::test {

/// `s` quoted for /bin/sh: '...', with each ' written as '\''.
inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

/// The file's bytes ("" when it cannot be read).
inline std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Writes `text` to `path`, making its folder first; fails the current test if it cannot.
inline void write_file(const std::filesystem::path& path, const std::string& text) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    EXPECT_TRUE(out.good()) << "cannot write " << path;
}

inline bool contains(const std::string& haystack, const std::string& needle) {
    return haystack.find(needle) != std::string::npos;
}

/// The image at `path`, or an empty image after a failed expectation saying why.
inline Image read_ok(const std::filesystem::path& path) {
    std::string error;
    auto img = read_image(path.string(), error);
    EXPECT_TRUE(img.has_value()) << error;
    return img ? *img : Image();
}

/// Same size, channels and bit-identical floats.
inline ::testing::AssertionResult identical(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels())
        return ::testing::AssertionFailure()
               << a.width() << "x" << a.height() << "x" << a.channels() << " vs " << b.width() << "x"
               << b.height() << "x" << b.channels();
    if (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) != 0) {
        size_t i = 0;
        while (i < a.size() && std::memcmp(a.data() + i, b.data() + i, sizeof(float)) == 0) ++i;
        return ::testing::AssertionFailure()
               << (a.empty() ? "empty images" : "first difference at value " + std::to_string(i));
    }
    return ::testing::AssertionSuccess();
}

}  // namespace texgraph::test
