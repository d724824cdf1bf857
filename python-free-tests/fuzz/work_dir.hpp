#pragma once
// The folder where a fuzz target writes the files it reads back (the readers take paths).

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace texgraph::fuzz {

/// temp/texgraph-fuzz-NAME-PID: made on the first call and removed when the process exits
/// (one name per target).
inline const std::filesystem::path& work_dir(const std::string& name) {
    struct Dir {
        std::filesystem::path path;
        explicit Dir(const std::string& n)
            : path(std::filesystem::temp_directory_path() /
                   ("texgraph-fuzz-" + n + "-" + std::to_string(getpid()))) {
            std::filesystem::create_directories(path);
        }
        ~Dir() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    };
    static const Dir dir(name);
    return dir.path;
}

}  // namespace texgraph::fuzz
