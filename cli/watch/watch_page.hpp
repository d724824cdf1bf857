#pragma once
// The page `texgraph watch` serves: the files of cli/watch/ (index.html, app.js, style.css),
// embedded into the binary when it is built (cmake/embed_files.cmake).

#include <string_view>
#include <vector>

namespace texgraph::cli {

struct WatchPageFile {
    const char* path;  // as served: "/", "/app.js", ...
    const char* type;  // its Content-Type
    std::string_view text;
};

const std::vector<WatchPageFile>& watch_page_files();

}  // namespace texgraph::cli
