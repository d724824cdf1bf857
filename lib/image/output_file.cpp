#include "image/output_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

namespace texgraph {

namespace fs = std::filesystem;

namespace {

// The registry of temporary files that exist now. A signal handler walks it with atomic loads
// and unlink() alone, so it is a fixed-size array of slots (and more blocks of them, linked
// once and never freed, if a process ever has more files open at once).
constexpr size_t kSlotsPerBlock = 64;
constexpr size_t kMaxPath = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };

struct Slot {
    std::atomic<int> state{kFree};
    char path[kMaxPath];
};
struct Block {
    Slot slots[kSlotsPerBlock];
    std::atomic<Block*> next{nullptr};
};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<Block*>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

Block g_first_block;
std::mutex g_grow_mutex;

Slot* slot_at(int registration) {
    Block* b = &g_first_block;
    for (int k = registration / static_cast<int>(kSlotsPerBlock); k > 0 && b; --k)
        b = b->next.load(std::memory_order_acquire);
    return b ? &b->slots[static_cast<size_t>(registration) % kSlotsPerBlock] : nullptr;
}

/// A registration number for `path`, or -1 when the path is too long to keep (the file is
/// then written all the same, only not removed by a signal handler).
int register_temporary(const std::string& path) {
    if (path.size() >= kMaxPath) return -1;
    int base = 0;
    for (Block* b = &g_first_block;; base += static_cast<int>(kSlotsPerBlock)) {
        for (size_t i = 0; i < kSlotsPerBlock; ++i) {
            int expected = kFree;
            if (b->slots[i].state.compare_exchange_strong(expected, kFilling, std::memory_order_acquire)) {
                std::memcpy(b->slots[i].path, path.c_str(), path.size() + 1);
                b->slots[i].state.store(kLive, std::memory_order_release);
                return base + static_cast<int>(i);
            }
        }
        Block* next = b->next.load(std::memory_order_acquire);
        if (!next) {
            const std::lock_guard<std::mutex> lock(g_grow_mutex);
            next = b->next.load(std::memory_order_acquire);
            if (!next) {
                next = new Block;  // never freed: the handler may be walking it
                b->next.store(next, std::memory_order_release);
            }
        }
        b = next;
    }
}

/// This host's name as it appears in temporary names: letters, digits, '.', '_' and '-'.
const std::string& host_tag() {
    static const std::string tag = [] {
        char name[256] = {};
        if (gethostname(name, sizeof name - 1) != 0 || name[0] == 0) std::strcpy(name, "localhost");
        std::string t;
        for (const char* p = name; *p && t.size() < 64; ++p) {
            const auto c = static_cast<unsigned char>(*p);
            t += std::isalnum(c) || c == '.' || c == '_' || c == '-' ? static_cast<char>(c) : '_';
        }
        return t;
    }();
    return tag;
}

bool all_digits(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// Whether `name` is a temporary file of this naming, made on this host by a process that no
/// longer exists.
bool stale_temporary(const std::string& name) {
    if (name.empty() || name[0] != '.') return false;
    const size_t tmp = name.rfind(".tmp-");
    if (tmp == std::string::npos || tmp == 0) return false;
    const std::string rest = name.substr(tmp + 5);  // HOST-PID-N
    const size_t last = rest.rfind('-');
    if (last == std::string::npos || last == 0) return false;
    const size_t middle = rest.rfind('-', last - 1);
    if (middle == std::string::npos) return false;
    const std::string host = rest.substr(0, middle), pid = rest.substr(middle + 1, last - middle - 1),
                      n = rest.substr(last + 1);
    if (host != host_tag() || !all_digits(pid) || !all_digits(n) || pid.size() > 9) return false;
    const pid_t p = static_cast<pid_t>(std::stol(pid));
    if (p <= 0 || p == getpid()) return false;
    return kill(p, 0) != 0 && errno == ESRCH;
}

/// Removes the stale temporary files of `folder`, once per folder and process.
void sweep_folder(const fs::path& folder) {
    static std::mutex mutex;
    static std::set<std::string> swept;
    {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!swept.insert(folder.string()).second) return;
    }
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!stale_temporary(name)) continue;
        struct stat st {};
        if (lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_uid != geteuid()) continue;
        unlink(it->path().c_str());
    }
}

std::string temporary_name(const fs::path& destination) {
    static std::atomic<unsigned> counter{0};
    const fs::path folder = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
    std::string name = ".";
    name += destination.filename().string();
    name += ".tmp-";
    name += host_tag();
    name += '-';
    name += std::to_string(getpid());
    name += '-';
    name += std::to_string(counter++);
    return (folder / name).string();
}

}  // namespace

std::string errno_message(int err) {
    std::string m = std::generic_category().message(err);
    // "No space left on device" -> "no space left on device"; acronyms stay as they are.
    if (m.size() > 1 && std::isupper(static_cast<unsigned char>(m[0])) &&
        std::islower(static_cast<unsigned char>(m[1])))
        m[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(m[0])));
    return m;
}

std::string likely_write_failure(const std::string& path) {
    struct stat st {};
    const uint64_t size = stat(path.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0;
    struct rlimit limit {};
    // A writer stops at the limit, or one buffer (up to a few hundred KiB) short of it.
    if (getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
        size + (1u << 20) >= static_cast<uint64_t>(limit.rlim_cur))
        return errno_message(EFBIG);
    const fs::path p(path);
    struct statvfs vfs {};
    const std::string folder = p.has_parent_path() ? p.parent_path().string() : ".";
    if (statvfs(folder.c_str(), &vfs) == 0 && static_cast<uint64_t>(vfs.f_bavail) * vfs.f_bsize < (1u << 20))
        return errno_message(ENOSPC);
    return "";
}

void unregister_temporary(int registration) {
    if (registration < 0) return;
    if (Slot* s = slot_at(registration)) s->state.store(kFree, std::memory_order_release);
}

void remove_temporaries_now() {
    for (Block* b = &g_first_block; b; b = b->next.load(std::memory_order_acquire))
        for (Slot& s : b->slots)
            if (s.state.load(std::memory_order_acquire) == kLive) unlink(s.path);
}

bool sync_folder(const std::string& folder, std::string& error) {
    const std::string dir = folder.empty() ? "." : folder;
    const int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        error = dir + ": cannot sync the folder: " + errno_message(errno);
        return false;
    }
    // Some file systems cannot sync a folder (EINVAL); their renames are as durable as they get.
    const bool ok = fsync(fd) == 0 || errno == EINVAL;
    const int err = errno;
    close(fd);
    if (!ok) error = dir + ": cannot sync the folder: " + errno_message(err);
    return ok;
}

OutputFile::~OutputFile() {
    if (m_fd >= 0) close(m_fd);
    if (m_registration >= 0) {
        unlink(m_path.c_str());
        unregister_temporary(m_registration);
    }
}

bool OutputFile::fail(int err) {
    if (m_errno == 0 && m_message.empty()) m_errno = err ? err : EIO;
    return false;
}

bool OutputFile::create_for(const std::string& destination) {
    const fs::path dest(destination);
    sweep_folder(dest.has_parent_path() ? dest.parent_path() : fs::path("."));
    m_path = temporary_name(dest);
    m_registration = register_temporary(m_path);
    m_fd = open(m_path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (m_fd < 0) {
        const int err = errno;
        unregister_temporary(m_registration);
        m_registration = -1;
        return fail(err);
    }
    return true;
}

bool OutputFile::write(const void* data, size_t size) {
    if (!write_at(data, size, m_position)) return false;
    m_position += size;
    return true;
}

bool OutputFile::write_at(const void* data, size_t size, uint64_t offset) {
    if (!ok() || m_fd < 0) return fail(EBADF);
    const char* p = static_cast<const char*>(data);
    for (size_t done = 0; done < size;) {
        const ssize_t n = pwrite(m_fd, p + done, size - done, static_cast<off_t>(offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return fail(n < 0 ? errno : EIO);
        done += static_cast<size_t>(n);
    }
    m_size = std::max(m_size, offset + size);
    return true;
}

long long OutputFile::read_at(void* data, size_t size, uint64_t offset) {
    if (!ok() || m_fd < 0) {
        fail(EBADF);
        return -1;
    }
    char* p = static_cast<char*>(data);
    size_t done = 0;
    while (done < size) {
        const ssize_t n = pread(m_fd, p + done, size - done, static_cast<off_t>(offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            fail(errno);
            return -1;
        }
        if (n == 0) break;
        done += static_cast<size_t>(n);
    }
    return static_cast<long long>(done);
}

bool OutputFile::finish(bool check_size) {
    if (m_fd < 0) return fail(EBADF);
    bool ok_now = ok();
    if (ok_now && fsync(m_fd) != 0) ok_now = fail(errno);
    struct stat st {};
    if (ok_now && fstat(m_fd, &st) != 0) ok_now = fail(errno);
    if (ok_now && check_size && static_cast<uint64_t>(st.st_size) != m_size) {
        m_message = "the file on disk holds " + std::to_string(st.st_size) + " bytes where " +
                    std::to_string(m_size) + " were written";
        ok_now = false;
    }
    const int closed = close(m_fd);
    m_fd = -1;
    if (ok_now && closed != 0) ok_now = fail(errno);
    return ok_now;
}

int OutputFile::release() {
    const int r = m_registration;
    m_registration = -1;
    return r;
}

std::string OutputFile::error() const { return m_errno ? errno_message(m_errno) : m_message; }

OutputFileBuf::OutputFileBuf(OutputFile& file) : m_file(file) { setp(m_buffer, m_buffer + sizeof m_buffer); }

OutputFileBuf::~OutputFileBuf() { flush_buffer(); }

bool OutputFileBuf::flush_buffer() {
    const auto n = static_cast<size_t>(pptr() - pbase());
    setp(m_buffer, m_buffer + sizeof m_buffer);
    return n == 0 || m_file.write(m_buffer, n);
}

OutputFileBuf::int_type OutputFileBuf::overflow(int_type c) {
    if (!flush_buffer()) return traits_type::eof();
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
    return c;
}

std::streamsize OutputFileBuf::xsputn(const char* s, std::streamsize n) {
    if (n < epptr() - pptr()) {
        std::memcpy(pptr(), s, static_cast<size_t>(n));
        pbump(static_cast<int>(n));
        return n;
    }
    if (!flush_buffer() || !m_file.write(s, static_cast<size_t>(n))) return 0;
    return n;
}

int OutputFileBuf::sync() { return flush_buffer() ? 0 : -1; }

OutputFileBuf::pos_type OutputFileBuf::seekoff(off_type off, std::ios_base::seekdir dir,
                                               std::ios_base::openmode which) {
    if (!(which & std::ios_base::out) || !flush_buffer()) return pos_type(off_type(-1));
    const auto base = static_cast<off_type>(dir == std::ios_base::beg   ? 0
                                            : dir == std::ios_base::cur ? m_file.position()
                                                                        : m_file.size());
    if (base + off < 0) return pos_type(off_type(-1));
    m_file.seek(static_cast<uint64_t>(base + off));
    return pos_type(base + off);
}

OutputFileBuf::pos_type OutputFileBuf::seekpos(pos_type pos, std::ios_base::openmode which) {
    return seekoff(off_type(pos), std::ios_base::beg, which);
}

}  // namespace texgraph
