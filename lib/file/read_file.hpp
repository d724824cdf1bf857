#pragma once
// Bounded file reading: every file texgraph reads whole (graph, sub-graph, manifest, scene,
// OBJ and sidecar files) goes through read_file(), so none can make it read more than its
// limit, whatever the file system says of the file's size.
//
// Common principles:
// - A path is read only if it names a regular file (not a folder, a FIFO or a device): a
//   FIFO would block, a device would never end.
// - Reading stops once more than `max_bytes` bytes are in (it reads 64 KiB at a time), even
//   from a file whose reported size is smaller (those in /proc report 0): more than
//   `max_bytes` is a failure, never a truncated text.
// - Failures are values (a FileReadFailure), never exceptions or messages: each reader says
//   them in its own words. Thread-safe; no state.

#include <cstdint>
#include <optional>
#include <string>
#include <system_error>

namespace texgraph {

/// Why read_file() returned nothing.
struct FileReadFailure {
    enum class Kind {
        Missing,      // no such file
        NotRegular,   // a folder, a FIFO, a device, ...
        SizeUnknown,  // the file system did not say its size
        TooLarge,     // over the limit: by its reported size, or by what was read
        CannotOpen,   // it exists but does not open (permissions, ...)
        CannotRead,   // a read failed
    };
    Kind kind = Kind::Missing;
    /// For Missing, NotRegular and SizeUnknown: the error std::filesystem::file_size gives
    /// for the path ("No such file or directory", "Is a directory", ...).
    std::error_code error;
    /// For TooLarge: the reported size, or the bytes read when the file held more than it said.
    std::uintmax_t size = 0;
    /// For CannotOpen: errno after the failed open (EACCES: permission denied).
    int open_errno = 0;
};

/// The bytes of the regular file at `path`, at most `max_bytes` of them; nullopt with
/// `failure` set otherwise.
std::optional<std::string> read_file(const std::string& path, std::uintmax_t max_bytes,
                                     FileReadFailure& failure);

}  // namespace texgraph
