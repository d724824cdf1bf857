// Fault injection for every writer of every command: a file-size limit (ulimit -f, with
// SIGXFSZ ignored, so writes fail with EFBIG) that lands in the first, the middle and the last
// bytes of the largest file, a read-only folder, an output path that is a folder, a full file
// system (a small tmpfs, where the machine lets the tests mount one), stale temporary files,
// concurrent writers and signals. After each failure: exit code 1 (128 + signal for a
// signal), a message naming the file and the reason, every file that was under a real name
// unchanged, and no temporary file left.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using texgraph::test::contains;
using texgraph::test::quote;
using texgraph::test::read_file;
using texgraph::test::run_command;
using texgraph::test::temp_dir;
using texgraph::test::write_file;

namespace {

std::string bin() { return quote(texgraph::test::texgraph_binary()); }
std::string sample(const std::string& name) {
    return quote(texgraph::test::source_dir() + "/samples/" + name);
}

/// Every file under `dir`, as paths relative to it, with its bytes.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
    return files;
}

/// A command that writes into the folder `{out}` (replaced by a quoted path). `setup` runs
/// once, before, in the folder `{in}` (inputs that the command reads).
struct Writer {
    std::string name, command, setup;
};

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
        s.replace(p, from.size(), to);
    return s;
}

std::string expand(const std::string& s, const std::string& in, const std::string& out) {
    return replace_all(replace_all(s, "{in}", in), "{out}", out);
}

std::string trim(const std::string& s) {
    const size_t b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
    return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

/// The writers of python-free-tests/data/write_faults/writers.txt.
const std::vector<Writer>& writers() {
    static const std::vector<Writer> w = [] {
        std::vector<Writer> list;
        std::istringstream lines(
            read_file(texgraph::test::source_dir() + "/python-free-tests/data/write_faults/writers.txt"));
        for (std::string line; std::getline(lines, line);) {
            if (trim(line).empty() || line[0] == '#') continue;
            line =
                replace_all(replace_all(line, "{samples}", quote(texgraph::test::source_dir() + "/samples")),
                            "{bin}", bin());
            const size_t a = line.find(" | "), b = line.find(" | ", a + 3);
            Writer wr{trim(line.substr(0, a)),
                      trim(line.substr(a + 3, b == std::string::npos ? b : b - a - 3)),
                      b == std::string::npos ? "" : trim(line.substr(b + 3))};
            list.push_back(wr);
        }
        return list;
    }();
    EXPECT_GE(w.size(), 20u);
    return w;
}

/// The writer called `name`.
const Writer& writer(const std::string& name) {
    for (const auto& w : writers())
        if (w.name == name) return w;
    ADD_FAILURE() << "no writer " << name;
    return writers().front();
}

/// Runs the writer once without faults into a new folder: its files (name -> bytes).
std::map<std::string, std::string> reference_run(const Writer& w, const std::string& in) {
    const std::string out = temp_dir();
    std::string log;
    EXPECT_EQ(run_command(bin() + " " + expand(w.command, quote(in), quote(out)) + " -q", &log), 0) << log;
    return snapshot(out);
}

/// The inputs folder of a writer, with its setup done.
std::string prepare_inputs(const Writer& w) {
    const std::string in = temp_dir();
    if (!w.setup.empty()) {
        std::string log;
        EXPECT_EQ(run_command(bin() + " " + expand(w.setup, quote(in), "") + " -q", &log), 0) << log;
    }
    return in;
}

/// A folder holding a file under each name the writer writes (old contents a failed run must
/// keep).
std::map<std::string, std::string> plant_old_files(const fs::path& out,
                                                   const std::map<std::string, std::string>& ref) {
    std::map<std::string, std::string> old;
    for (const auto& [name, bytes] : ref) {
        old[name] = "old contents of " + name + "\n";
        write_file(out / name, old[name]);
    }
    return old;
}

/// Asserts the outcome of a failed run: `code`, the message, the old files untouched and
/// nothing else in the folder.
void expect_failed_cleanly(int code, int expected_code, const std::string& log, const std::string& reason,
                           const fs::path& out, const std::map<std::string, std::string>& old) {
    EXPECT_EQ(code, expected_code) << log;
    EXPECT_TRUE(contains(log, reason)) << "expected '" << reason << "' in:\n" << log;
    EXPECT_FALSE(contains(log, "\nwrote ") || log.rfind("wrote ", 0) == 0) << log;
    EXPECT_EQ(snapshot(out), old) << log;
}

/// Whether the tests may mount a tmpfs (root with CAP_SYS_ADMIN, as in CI).
bool can_mount() {
    if (geteuid() != 0) return false;
    const std::string probe = temp_dir();
    if (mount("tmpfs", probe.c_str(), "tmpfs", 0, "size=64k") != 0) return false;
    umount(probe.c_str());
    return true;
}

/// A tmpfs of `size` mounted on a new folder for the life of the object.
struct Tmpfs {
    std::string dir;
    bool mounted = false;
    Tmpfs(const std::string& options, unsigned long flags = 0) : dir(temp_dir()) {
        mounted = mount("tmpfs", dir.c_str(), "tmpfs", flags, options.c_str()) == 0;
    }
    ~Tmpfs() {
        if (mounted) umount2(dir.c_str(), MNT_DETACH);
    }
};

}  // namespace

// ulimit -f counts 1024-byte blocks: 0 fails the first write (the header), half the largest
// file fails in its middle, and seven eighths of it in its last eighth.
TEST(WriteFaults, EveryWriterUnderAFileSizeLimitFailsCleanly) {
    for (const Writer& w : writers()) {
        SCOPED_TRACE(w.name);
        const std::string in = prepare_inputs(w);
        const auto ref = reference_run(w, in);
        ASSERT_FALSE(ref.empty()) << w.name << " wrote nothing";
        size_t largest = 0;
        for (const auto& [name, bytes] : ref) largest = std::max(largest, bytes.size());
        // The last limit stops the file in its last eighth: a mipmapped TIFF's size varies from
        // run to run (OpenImageIO's TIFF writer; by more than 2 KiB of 70 KiB under load), so a
        // limit just short of the reference run's size is not always short.
        const size_t near_end = largest * 7 / 8 / 1024;
        for (const size_t blocks : {size_t{0}, largest / 2048, near_end}) {
            SCOPED_TRACE("ulimit -f " + std::to_string(blocks) + " (largest file " + std::to_string(largest) +
                         " bytes)");
            const fs::path out = temp_dir();
            const auto old = plant_old_files(out, ref);
            std::string log;
            const int code = run_command(
                "bash -c " + quote("trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; exec " + bin() +
                                   " " + expand(w.command, quote(in), quote(out.string()))),
                &log);
            // A report records the failure where its own (small) write passes, else stays old.
            if (ref.count("r.json")) {
                const std::string report = read_file(out / "r.json");
                EXPECT_TRUE(report == old.at("r.json") || contains(report, "\"status\": \"failed\""))
                    << report;
                write_file(out / "r.json", old.at("r.json"));
            }
            expect_failed_cleanly(code, 1, log, "write failed: file too large", out, old);
        }
    }
}

TEST(WriteFaults, AReadOnlyFolderIsPermissionDenied) {
    // Root writes into any folder whatever its mode: the command runs as 'nobody' then.
    const bool root = geteuid() == 0;
    if (root && run_command("command -v setpriv") != 0) GTEST_SKIP() << "running as root without setpriv";
    for (const char* name :
         {"bake_png", "bake_exr", "bake_vdb", "bake_mips_dds", "mip_exr", "preview", "assemble"}) {
        const Writer* w = &writer(name);
        SCOPED_TRACE(w->name);
        const std::string in = prepare_inputs(*w);
        const auto ref = reference_run(*w, in);
        const fs::path out = temp_dir();
        const auto old = plant_old_files(out, ref);
        fs::permissions(in, fs::perms::all);  // readable by 'nobody'
        for (const auto& e : fs::directory_iterator(in)) fs::permissions(e.path(), fs::perms::all);
        fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                 fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
        const std::string as = root ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
        std::string log;
        const int code =
            run_command(as + bin() + " " + expand(w->command, quote(in), quote(out.string())), &log);
        fs::permissions(out, fs::perms::all);
        expect_failed_cleanly(code, 1, log, "cannot create the file: permission denied", out, old);
    }
}

TEST(WriteFaults, AReadOnlyFileSystemIsNamed) {
    if (!can_mount()) GTEST_SKIP() << "needs root to mount a tmpfs";
    Tmpfs ro("size=1m", MS_RDONLY);
    ASSERT_TRUE(ro.mounted);
    std::string log;
    const int code = run_command(bin() + " bake " + sample("marble.json") + " --size 32 --output albedo -o " +
                                     quote(ro.dir + "/a.png"),
                                 &log);
    EXPECT_EQ(code, 1) << log;
    EXPECT_TRUE(contains(log, ro.dir + "/a.png: cannot create the file: read-only file system")) << log;
}

TEST(WriteFaults, AnOutputPathThatIsAFolderIsRefusedAndKept) {
    for (const char* ext : {"png", "exr", "vdb"}) {
        SCOPED_TRACE(ext);
        const fs::path out = temp_dir();
        const fs::path target = out / (std::string("a.") + ext);
        write_file(target / "inside.txt", "a file inside the folder\n");
        const std::string graph =
            std::string(ext) == "vdb" ? sample("cloud_volume.json") : sample("marble.json");
        const std::string size = std::string(ext) == "vdb" ? "16x16x16" : "32 --output albedo";
        const auto before = snapshot(out);
        std::string log;
        const int code =
            run_command(bin() + " bake " + graph + " --size " + size + " -o " + quote(target.string()), &log);
        expect_failed_cleanly(code, 1, log, target.string() + ": cannot write the file: it is a folder", out,
                              before);
    }
}

TEST(WriteFaults, AFullFileSystemIsNoSpaceLeftOnDevice) {
    if (!can_mount()) GTEST_SKIP() << "needs root to mount a tmpfs";
    for (const char* name : {"bake_png", "bake_tif", "bake_exr", "bake_mips_dds", "bake_vdb", "bake_profile",
                             "mip_exr", "preview_turntable", "assemble"}) {
        const Writer* w = &writer(name);
        SCOPED_TRACE(w->name);
        const std::string in = prepare_inputs(*w);
        const auto ref = reference_run(*w, in);
        size_t total = 0;
        for (const auto& [n, bytes] : ref) total += bytes.size();
        // Room for the old files and about half of the new ones, in tmpfs's 4 KiB pages.
        Tmpfs small("size=" + std::to_string(4 * (ref.size() + total / 2 / 4096)) + "k");
        ASSERT_TRUE(small.mounted);
        const auto old = plant_old_files(small.dir, ref);
        std::string log;
        const int code = run_command(bin() + " " + expand(w->command, quote(in), quote(small.dir)), &log);
        expect_failed_cleanly(code, 1, log, "no space left on device", small.dir, old);
    }
}

TEST(WriteFaults, ABatchMarksTheFailedJobAndGoesOn) {
    const fs::path dir = temp_dir();
    write_file(dir / "batch.json", R"({"texgraph_batch": 1, "jobs": [
        {"graph": ")" + texgraph::test::source_dir() +
                                       R"(/samples/marble.json", "size": 256, "outputs": ["albedo"],
         "output": "out/big.png"},
        {"graph": ")" + texgraph::test::source_dir() +
                                       R"(/samples/marble.json", "size": 8, "outputs": ["albedo"],
         "output": "out/small.png"}]})");
    std::string log;
    // 16 KiB: the 8x8 image fits, the 256x256 one does not.
    const int code = run_command(
        "cd " + quote(dir.string()) + " && bash -c " +
            quote("trap '' XFSZ; ulimit -f 16; exec " + bin() + " batch batch.json --report report.json"),
        &log);
    EXPECT_EQ(code, 1) << log;
    EXPECT_TRUE(contains(log, "out/big.png: write failed: file too large")) << log;
    EXPECT_TRUE(contains(log, "1 of 2 jobs failed (jobs 0)")) << log;
    EXPECT_FALSE(fs::exists(dir / "out/big.png"));
    EXPECT_TRUE(fs::exists(dir / "out/small.png"));
    const std::string report = read_file(dir / "report.json");
    EXPECT_TRUE(contains(report, "\"failed\": 1")) << report;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        EXPECT_FALSE(contains(e.path().filename().string(), ".tmp-")) << e.path();
}

TEST(WriteFaults, AReportThatCannotBeWrittenFailsTheRun) {
    const fs::path dir = temp_dir();
    write_file(dir / "report.json/inside.txt", "a folder where the report should go\n");
    std::string log;
    const int code = run_command(bin() + " bake " + sample("marble.json") + " --size 16 --output albedo -o " +
                                     quote((dir / "a.png").string()) + " --report " +
                                     quote((dir / "report.json").string()),
                                 &log);
    EXPECT_EQ(code, 1) << log;
    EXPECT_TRUE(contains(log, (dir / "report.json").string() + ": cannot write the file: it is a folder"))
        << log;
}

// A process killed with SIGKILL leaves its temporary file; the next command that writes into
// that folder removes it, and only it: not a live process's, not another host's, not a file of
// another name.
TEST(WriteFaults, StaleTemporaryFilesOfDeadProcessesAreRemoved) {
    const fs::path out = temp_dir();
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    std::string pid_text;
    ASSERT_EQ(run_command("sh -c 'echo $$'", &pid_text), 0);
    const int dead = std::stoi(pid_text);
    ASSERT_NE(kill(dead, 0), 0);
    const std::string stale = ".a.png.tmp-" + std::string(host) + "-" + std::to_string(dead) + "-0";
    const std::string live = ".a.png.tmp-" + std::string(host) + "-" + std::to_string(getpid()) + "-0";
    const std::string other_host = ".a.png.tmp-some-other-host-" + std::to_string(dead) + "-0";
    const std::string old_style = ".a.png.tmp-" + std::to_string(dead) + "-0";
    for (const auto& n : {stale, live, other_host, old_style, std::string("notes.tmp-1-2")})
        write_file(out / n, "partial\n");
    std::string log;
    ASSERT_EQ(run_command(bin() + " bake " + sample("marble.json") + " --size 16 --output albedo -o " +
                              quote((out / "b.png").string()),
                          &log),
              0)
        << log;
    EXPECT_FALSE(fs::exists(out / stale));
    for (const auto& n : {live, other_host, old_style, std::string("notes.tmp-1-2")})
        EXPECT_TRUE(fs::exists(out / n)) << n;
    EXPECT_TRUE(fs::exists(out / "b.png"));
}

// Two processes baking different pictures to one path at once: each succeeds, and the file is
// then exactly one of the two pictures.
TEST(WriteFaults, ConcurrentWritersLeaveOneCompleteFile) {
    const fs::path dir = temp_dir();
    for (const char* ext : {"png", "exr", "vdb"}) {
        SCOPED_TRACE(ext);
        const bool vdb = std::string(ext) == "vdb";
        const std::string graph = vdb ? sample("cloud_volume.json") : sample("marble.json");
        const std::string size = vdb ? "24x24x24" : "192 --output albedo";
        std::string refs[2];
        for (int s = 0; s < 2; ++s) {
            const fs::path ref = dir / ("ref" + std::to_string(s) + "." + ext);
            ASSERT_EQ(run_command(bin() + " bake " + graph + " --size " + size +
                                  " --set seed=" + std::to_string(s + 1) + " -q -o " + quote(ref.string())),
                      0);
            refs[s] = read_file(ref);
        }
        ASSERT_NE(refs[0], refs[1]);
        const fs::path target = dir / (std::string("shared.") + ext);
        for (int round = 0; round < 3; ++round) {
            std::string cmd;
            for (int s = 0; s < 2; ++s)
                cmd += bin() + " bake " + graph + " --size " + size + " --set seed=" + std::to_string(s + 1) +
                       " -q -o " + quote(target.string()) + " & p" + std::to_string(s) + "=$!; ";
            std::string log;
            EXPECT_EQ(run_command("bash -c " + quote(cmd + "wait $p0 && wait $p1"), &log), 0) << log;
            const std::string got = read_file(target);
            EXPECT_TRUE(got == refs[0] || got == refs[1]) << "round " << round << ": a mixed or partial file";
        }
    }
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_FALSE(contains(e.path().filename().string(), ".tmp-")) << e.path();
}

namespace {

/// Whether `dir` holds a temporary file of texgraph's naming.
bool has_temporary(const fs::path& dir) {
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (contains(it->path().filename().string(), ".tmp-")) return true;
    return false;
}

/// Whether process `pid` runs texgraph and has a handler for `sig` (its SigCgt mask in /proc):
/// texgraph's main() has started.
bool catches(pid_t pid, int sig) {
    // Not the shell that is about to exec it, which catches signals of its own.
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec);
    if (ec || exe != fs::canonical(texgraph::test::texgraph_binary(), ec)) return false;
    const std::string status = read_file("/proc/" + std::to_string(pid) + "/status");
    const size_t at = status.find("SigCgt:");
    if (at == std::string::npos) return false;
    const unsigned long long mask = std::stoull(status.substr(at + 7), nullptr, 16);
    return (mask >> (sig - 1)) & 1;
}

/// Starts `command` (its output to `log`), sends `sig` once a temporary file appears in
/// `watch` (while_writing) or `delay_ms` after its handlers are in place (before it writes),
/// and returns the exit code, or -1 when the command ended before the moment came.
int signal_command(const std::string& command, const fs::path& watch, int sig, bool while_writing,
                   int delay_ms, const fs::path& log) {
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", ("exec " + command + " >" + quote(log.string()) + " 2>&1").c_str(),
              static_cast<char*>(nullptr));
        _exit(127);
    }
    auto start = std::chrono::steady_clock::now();
    bool started = false;
    int status = 0;
    for (;;) {
        if (waitpid(pid, &status, WNOHANG) == pid) return -1;  // finished first
        if (!started && catches(pid, sig)) {
            started = true;
            start = std::chrono::steady_clock::now();
        }
        const auto ms =
            std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start)
                .count();
        if (while_writing ? has_temporary(watch) : started && ms >= delay_ms) break;
        if (ms > 120000) break;
        std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    kill(pid, sig);
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

}  // namespace

// SIGINT, SIGTERM and SIGHUP (a job system's cancel or preemption) while a command computes or
// while it writes: exit code 128 + signal, every temporary file removed, old outputs intact.
TEST(WriteFaults, SignalsRemoveTemporaryFilesAndKeepOldOutputs) {
    const std::string in = temp_dir();
    std::string log;
    // Inputs large enough that writing their outputs takes a while.
    ASSERT_EQ(run_command(bin() + " bake " + sample("marble.json") + " --size 1024 --output albedo -q -o " +
                              quote(in + "/src.png") + " && " + bin() + " bake " + sample("marble.json") +
                              " --size 2048 --output albedo -q --region 0,0,1024,2048 -o " +
                              quote(in + "/t0.exr") + " && " + bin() + " bake " + sample("marble.json") +
                              " --size 2048 --output albedo -q --region 1024,0,2048,2048 -o " +
                              quote(in + "/t1.exr"),
                          &log),
              0)
        << log;
    write_file(fs::path(in) / "batch.json",
               R"({"texgraph_batch": 1, "jobs": [{"graph": ")" + texgraph::test::source_dir() +
                   R"(/samples/marble.json", "size": 1536, "output": "{out}/b_{output}.exr"}]})");
    struct Case {
        std::string name, command, output;
    };
    const std::vector<Case> cases = {
        {"bake", "bake " + sample("marble.json") + " --size 1536 --mips -o {out}/m_{output}.exr",
         "m_albedo.exr"},
        {"batch", "batch {in}/batch.json", "b_albedo.exr"},
        {"mip", "mip {in}/src.png -o {out}/m.exr --filter lanczos3", "m.exr"},
        {"preview",
         "preview --mesh sphere --graph " + sample("marble.json") + " --size 1536x1536 -o {out}/p.png",
         "p.png"},
        {"assemble", "assemble {in}/t0.exr {in}/t1.exr -o {out}/whole.exr", "whole.exr"},
    };
    const int signals[] = {SIGTERM, SIGINT, SIGHUP};
    int k = 0;
    for (const Case& c : cases)
        for (const bool while_writing : {false, true}) {
            const int sig = signals[k++ % 3];
            SCOPED_TRACE(c.name + (while_writing ? ", while writing" : ", while computing") + ", signal " +
                         std::to_string(sig));
            const fs::path out = temp_dir();
            write_file(out / c.output, "old output\n");
            std::string command = expand(c.command, quote(in), quote(out.string()));
            if (c.name == "batch") {
                write_file(out / "batch.json",
                           replace_all(read_file(fs::path(in) / "batch.json"), "{out}", out.string()));
                command = "batch " + quote((out / "batch.json").string());
            }
            const fs::path log_path = fs::path(temp_dir()) / "log.txt";
            const int code = signal_command(bin() + " " + command, out, sig, while_writing, 30, log_path);
            const std::string printed = read_file(log_path);
            ASSERT_NE(code, -1) << "the command ended before the signal could be sent:\n" << printed;
            EXPECT_EQ(code, 128 + sig) << printed;
            EXPECT_FALSE(has_temporary(out)) << printed;
            EXPECT_EQ(read_file(out / c.output), "old output\n");
        }
}
