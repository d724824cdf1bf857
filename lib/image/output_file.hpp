#pragma once
// Output files that never pass a failed write off as a finished one.
//
// Common principles:
// - OutputFile writes a new file through checked system calls. Every write, the fsync and
//   the close are checked and the first failure is kept (its errno: "no space left on
//   device", "file too large", "permission denied"); finish() then compares the size on
//   disk with the bytes written. A file that finish() accepted is complete on stable
//   storage, so a power cut after it leaves the whole file (once renamed) or none.
// - Files under construction carry the temporary name `.NAME.tmp-HOST-PID-N` in their
//   destination's folder (hidden, matched by the ignore rule `*.tmp-*`). While one exists it
//   is registered, so that remove_temporaries_now() (async-signal-safe: the CLI calls it
//   from its SIGINT/SIGTERM/SIGHUP handler) can delete every one of them.
// - The first temporary file of a process in a folder sweeps that folder: temporary files of
//   this naming left by a process of this host that no longer exists (killed with SIGKILL,
//   or by a power cut) are removed. Files of other names, of other hosts (a shared network
//   folder) or of live processes are never touched.
// - Thread-safe: any number of OutputFiles may be open at once on any threads.

#include <cstddef>
#include <cstdint>
#include <streambuf>
#include <string>

namespace texgraph {

class OutputFile {
public:
    OutputFile() = default;
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;
    /// Closes and removes the temporary file unless finish() and release() have run.
    ~OutputFile();

    /// Creates a new, empty temporary file for `destination` (in its folder; the folder must
    /// exist) and registers it. False (error() set) when it cannot be created.
    bool create_for(const std::string& destination);
    /// The temporary file's path (empty before create_for()).
    const std::string& path() const { return m_path; }

    /// Writes at the current position, then moves it past the bytes. False after any failure
    /// (this call's or an earlier one's).
    bool write(const void* data, size_t size);
    /// Writes at `offset` without moving the current position.
    bool write_at(const void* data, size_t size, uint64_t offset);
    /// Reads back bytes already written (fewer at the end of the file): the count read, or
    /// -1 on failure (error() set).
    long long read_at(void* data, size_t size, uint64_t offset);
    void seek(uint64_t offset) { m_position = offset; }
    uint64_t position() const { return m_position; }
    /// One past the last byte written so far.
    uint64_t size() const { return m_size; }

    /// Flushes the file to stable storage (fsync), checks that the file on disk holds
    /// exactly size() bytes, and closes it. False (error() set) on any failure now or before.
    /// `check_size` false: another writer filled the file by its path (the caller checks it).
    bool finish(bool check_size = true);
    /// Forgets the temporary file without removing it: its new owner (a transaction that
    /// renames it into place) takes over, with `temporary_registration()`.
    int release();

    bool ok() const { return m_errno == 0 && m_message.empty(); }
    /// Why the file failed ("no space left on device", ...), empty while ok().
    std::string error() const;

private:
    bool fail(int err);
    int m_fd = -1;
    int m_registration = -1;
    int m_errno = 0;
    std::string m_message;  // a failure that has no errno (a size mismatch)
    std::string m_path;
    uint64_t m_position = 0, m_size = 0;
};

/// A std::streambuf that writes through an OutputFile (for writers that take a std::ostream:
/// OpenVDB's archives, JSON). Seekable (tellp/seekp), buffered; pubsync() flushes the buffer.
class OutputFileBuf : public std::streambuf {
public:
    explicit OutputFileBuf(OutputFile& file);
    ~OutputFileBuf() override;

protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;
    int sync() override;
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override;
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override;

private:
    bool flush_buffer();
    OutputFile& m_file;
    char m_buffer[1 << 16];
};

/// The message for an errno value, as texgraph prints it: "no space left on device".
std::string errno_message(int err);

/// For a write that failed inside a library that wrote `path` itself and kept no errno
/// (OpenImageIO's TIFF writer): "file too large" when the file reached this process's file
/// size limit, "no space left on device" when its file system is full, else "".
std::string likely_write_failure(const std::string& path);

/// Removes the registered file of `registration` (from OutputFile::release()) from the
/// registry, after its owner renamed or removed it.
void unregister_temporary(int registration);

/// Deletes every registered temporary file. Async-signal-safe (unlink only); for a signal
/// handler that then exits.
void remove_temporaries_now();

/// Makes the renames and removals done in `folder` durable (fsync of the folder). False
/// (error set) when the folder cannot be synced.
bool sync_folder(const std::string& folder, std::string& error);

}  // namespace texgraph
