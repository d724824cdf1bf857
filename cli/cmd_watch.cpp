// texgraph watch GRAPH.json [--port N] [--size N] [--host H] [--mesh M]: a local web page that
// shows every node of the graph, its outputs, its parameters and the material on a mesh, baked
// again whenever the graph file or a file it reads is saved (docs/watch.md).
//
// Three threads besides the HTTP server's: the worker (WatchSession::rebuild, one at a time),
// the file watcher (inotify on the folders of the watched files; a burst of events within
// kDebounce is one change) and the signal thread (SIGINT, SIGTERM, SIGHUP stop the server; the
// process then exits 0, having written no file).

#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "commands.hpp"
#include "common.hpp"
#include "image/color_space.hpp"
#include "mesh/mesh.hpp"
#include "watch/watch_page.hpp"
#include "watch_session.hpp"
// Last: with zlib support it includes zlib.h, whose z_const macro breaks graph/eval.hpp.
#include <httplib.h>

namespace texgraph::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr auto kDebounce = std::chrono::milliseconds(15);
constexpr size_t kMaxBody = 64 * 1024;      // bytes of a request body
constexpr int kMaxRequestsPerSecond = 400;  // beyond: 429
constexpr int kMaxPreviewSide = 1024;

struct WatchArgs {
    std::string graph, host = "127.0.0.1", mesh = "sphere";
    int port = 8765, size = 512, threads = 0;
};

/// Wakes the worker; rebuilds asked for while one runs make one more. Keeps when the first
/// change of the pending ones was seen, for the state's latency figure.
class Trigger {
public:
    using Clock = std::chrono::steady_clock;
    void fire(Clock::time_point seen = Clock::now()) {
        std::lock_guard lock(m_mutex);
        if (!m_pending) m_seen = seen;
        m_pending = true;
        m_cv.notify_all();
    }
    void stop() {
        std::lock_guard lock(m_mutex);
        m_stopped = true;
        m_cv.notify_all();
    }
    /// Waits for a fire() (the time of the first change it stands for) or stop() (nullopt).
    std::optional<Clock::time_point> wait() {
        std::unique_lock lock(m_mutex);
        m_cv.wait(lock, [&] { return m_pending || m_stopped; });
        m_pending = false;
        if (m_stopped) return std::nullopt;
        return m_seen;
    }

private:
    std::mutex m_mutex;
    std::condition_variable m_cv;
    bool m_pending = false, m_stopped = false;
    Clock::time_point m_seen;
};

/// inotify on the folders of the session's files (editors save by renaming a new file over
/// the old one, so the folder is watched, not the file).
void watch_files(WatchSession& session, Trigger& trigger, int stop_fd, std::atomic<uint64_t>& rebuilt) {
    const int fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (fd < 0) {
        print_error(std::string("inotify: ") + std::strerror(errno) + "; changes are not followed");
        return;
    }
    std::map<int, fs::path> folders;       // watch descriptor -> folder
    std::set<std::string> files;           // absolute paths
    uint64_t seen_version = ~uint64_t{0};  // of the session when `files` were taken
    bool whole_folders = false;
    auto refresh = [&] {
        const uint64_t v = rebuilt.load();
        if (v == seen_version) return;
        seen_version = v;
        whole_folders = session.watch_whole_folders();
        std::set<std::string> now;
        for (const auto& f : session.watched_files()) now.insert(f);
        if (now == files) return;
        files = now;
        for (const auto& [wd, dir] : folders) inotify_rm_watch(fd, wd);
        folders.clear();
        std::set<fs::path> dirs;
        for (const auto& f : files) dirs.insert(fs::path(f).parent_path());
        for (const auto& d : dirs) {
            const int wd = inotify_add_watch(
                fd, d.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO | IN_CREATE | IN_DELETE | IN_MODIFY | IN_ATTRIB);
            if (wd >= 0) folders[wd] = d;
        }
    };
    alignas(inotify_event) char buf[16384];
    // Reads what is queued; whether a watched file changed.
    auto drain = [&] {
        bool hit = false;
        for (;;) {
            const ssize_t n = read(fd, buf, sizeof buf);
            if (n <= 0) break;
            for (ssize_t off = 0; off < n;) {
                const auto* e = reinterpret_cast<const inotify_event*>(buf + off);
                if (e->len > 0 && folders.count(e->wd) &&
                    (whole_folders || files.count((folders.at(e->wd) / e->name).lexically_normal().string())))
                    hit = true;
                off += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
            }
        }
        return hit;
    };
    refresh();
    for (;;) {
        pollfd fds[2] = {{fd, POLLIN, 0}, {stop_fd, POLLIN, 0}};
        if (poll(fds, 2, 200) < 0 && errno != EINTR) break;
        if (fds[1].revents) break;
        if (fds[0].revents && drain()) {
            const auto seen = std::chrono::steady_clock::now();
            // The rest of the burst (an editor's write, rename and chmod) joins this change.
            while (poll(fds, 1, static_cast<int>(kDebounce.count())) > 0) drain();
            trigger.fire(seen);
        }
        refresh();
    }
    close(fd);
}

void send_image(httplib::Response& res, const WatchImage& img) {
    const Image& im = *img.image;
    res.set_header("X-Width", std::to_string(im.width()));
    res.set_header("X-Height", std::to_string(im.height()));
    res.set_header("X-Channels", std::to_string(im.channels()));
    res.set_header("X-Srgb", img.srgb ? "1" : "0");
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::string(reinterpret_cast<const char*>(im.data()), im.size() * sizeof(float)),
                    "application/octet-stream");
}

bool valid_id(const std::string& s) {
    return !s.empty() && s.size() <= 256 &&
           s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.:") ==
               std::string::npos;
}

double number_param(const httplib::Request& req, const char* name, double fallback, double lo, double hi) {
    if (!req.has_param(name)) return fallback;
    try {
        const double v = std::stod(req.get_param_value(name));
        return std::isfinite(v) ? std::clamp(v, lo, hi) : fallback;
    } catch (const std::exception&) {
        return fallback;
    }
}

void error_reply(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_content(json({{"error", message}}).dump(), "application/json");
}

int run_watch(const WatchArgs& a) {
    if (a.mesh != "sphere" && a.mesh != "cube" && a.mesh != "plane" && a.mesh != "torus") {
        try {
            validate_mesh(load_obj(a.mesh), a.mesh);
        } catch (const MeshError& e) {
            print_error(std::string("--mesh: ") + e.what());
            return kExitBadInput;
        }
    }
    std::error_code ec;
    if (!fs::is_regular_file(a.graph, ec)) {
        print_error(a.graph + ": no such file");
        return kExitBadInput;
    }
    if (a.host != "127.0.0.1" && a.host != "localhost" && a.host != "::1")
        std::cerr
            << "texgraph: warning: --host " << a.host
            << ": the page is served beyond this machine, to anyone who can reach it (no authentication)\n";

    // Signals go to the signal thread only (blocked here, before any thread starts).
    sigset_t signals;
    sigemptyset(&signals);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&signals, s);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    WatchOptions wo;
    wo.graph = a.graph;
    wo.size = a.size;
    wo.mesh = a.mesh;
    wo.threads = a.threads;
    wo.low = std::min(a.size, 128);
    wo.thumb = std::min(a.size, 64);
    WatchSession session(wo);
    Trigger trigger;
    std::atomic<uint64_t> rebuilt{0};

    httplib::Server server;
    server.set_payload_max_length(kMaxBody);
    server.set_read_timeout(5, 0);
    server.set_write_timeout(5, 0);
    // Headers and body go out as separate writes: without this, Nagle's algorithm holds the
    // body of a small answer (the long-polled state) until the client's delayed ACK, 40 ms.
    server.set_tcp_nodelay(true);
    // Requests per second, all clients together: the page needs a few dozen.
    std::mutex rate_mutex;
    auto window = std::chrono::steady_clock::now();
    int in_window = 0;
    server.set_pre_routing_handler([&](const httplib::Request&, httplib::Response& res) {
        std::lock_guard lock(rate_mutex);
        const auto now = std::chrono::steady_clock::now();
        if (now - window > std::chrono::seconds(1)) window = now, in_window = 0;
        if (++in_window > kMaxRequestsPerSecond) {
            error_reply(res, 429, "too many requests");
            return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    for (const auto& f : watch_page_files())
        server.Get(f.path, [f](const httplib::Request&, httplib::Response& res) {
            res.set_header("Cache-Control", "no-store");
            res.set_content(std::string(f.text), f.type);
        });
    server.Get("/api/state", [&](const httplib::Request& req, httplib::Response& res) {
        if (req.has_param("after")) {
            // A version after `after`; with `full`, one whose full pass is done (or has errors).
            uint64_t after = static_cast<uint64_t>(number_param(req, "after", 0, 0, 1e18));
            const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
            while (std::chrono::steady_clock::now() < until) {
                const uint64_t v =
                    session.wait_newer(after, std::chrono::duration_cast<std::chrono::milliseconds>(
                                                  until - std::chrono::steady_clock::now()));
                if (v <= after || !req.has_param("full") || session.settled()) break;
                after = v;
            }
        }
        res.set_header("Cache-Control", "no-store");
        res.set_content(session.state().dump(), "application/json");
    });
    server.Get(R"(/api/node/([^/]+))", [&](const httplib::Request& req, httplib::Response& res) {
        const std::string id = req.matches[1];
        if (!valid_id(id)) return error_reply(res, 400, "bad node id");
        const auto img = session.node_image(id, req.has_param("full"));
        if (!img) return error_reply(res, 404, "no node '" + id + "'");
        send_image(res, *img);
    });
    server.Get(R"(/api/output/([^/]+))", [&](const httplib::Request& req, httplib::Response& res) {
        const std::string name = req.matches[1];
        if (!valid_id(name)) return error_reply(res, 400, "bad output name");
        const auto img = session.output_image(name);
        if (!img) return error_reply(res, 404, "no output '" + name + "'");
        send_image(res, *img);
    });
    std::mutex preview_mutex;  // one render at a time: each uses every core
    server.Get("/api/preview", [&](const httplib::Request& req, httplib::Response& res) {
        const int w = static_cast<int>(number_param(req, "w", 384, 16, kMaxPreviewSide));
        const int h = static_cast<int>(number_param(req, "h", 384, 16, kMaxPreviewSide));
        std::lock_guard lock(preview_mutex);
        const auto frame =
            session.preview(static_cast<float>(number_param(req, "yaw", 0, -1e4, 1e4)),
                            static_cast<float>(number_param(req, "pitch", 0.35, -1.5, 1.5)), w, h);
        if (!frame) return error_reply(res, 404, "no material yet");
        // RGBA8, sRGB-encoded, for the page's canvas.
        std::string rgba(static_cast<size_t>(w) * h * 4, '\0');
        for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i)
            for (size_t c = 0; c < 4; ++c) {
                const float v = frame->data()[i * 4 + c];
                const float e = c < 3 ? srgb_encode(std::clamp(v, 0.0f, 1.0f)) : std::clamp(v, 0.0f, 1.0f);
                rgba[i * 4 + c] = static_cast<char>(static_cast<unsigned char>(std::lround(e * 255.0f)));
            }
        res.set_header("X-Width", std::to_string(w));
        res.set_header("X-Height", std::to_string(h));
        res.set_content(rgba, "application/octet-stream");
    });
    server.Post("/api/parameters", [&](const httplib::Request& req, httplib::Response& res) {
        const json body = json::parse(req.body, nullptr, false);
        if (body.is_discarded()) return error_reply(res, 400, "expected JSON");
        if (std::string e = session.set_overrides(body); !e.empty()) return error_reply(res, 400, e);
        trigger.fire();
        res.set_content(json({{"ok", true}}).dump(), "application/json");
    });
    server.Post("/api/save", [&](const httplib::Request&, httplib::Response& res) {
        if (std::string e = session.save_defaults(); !e.empty()) return error_reply(res, 400, e);
        trigger.fire();
        res.set_content(json({{"ok", true}}).dump(), "application/json");
    });

    const int port =
        a.port == 0 ? server.bind_to_any_port(a.host) : (server.bind_to_port(a.host, a.port) ? a.port : -1);
    if (port < 0) {
        print_error("--port: cannot listen on " + a.host + ":" + std::to_string(a.port));
        return kExitFailure;
    }
    const int stop_fd = eventfd(0, EFD_CLOEXEC);
    std::atomic<bool> exiting{false};
    std::thread signal_thread([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        if (exiting) return;  // woken by the exit path below
        std::cerr << "texgraph: stopped by "
                  << (sig == SIGINT    ? "SIGINT"
                      : sig == SIGTERM ? "SIGTERM"
                                       : "SIGHUP")
                  << "\n";
        server.stop();
    });
    std::thread worker([&] {
        std::optional<Trigger::Clock::time_point> seen = Trigger::Clock::now();
        do {
            try {
                session.rebuild(*seen);
            } catch (const std::exception& e) {  // out of memory: the server goes on
                print_error(std::string("rebuild: ") + e.what());
            }
            ++rebuilt;
        } while ((seen = trigger.wait()));
    });
    std::thread watcher([&] { watch_files(session, trigger, stop_fd, rebuilt); });
    std::cout << "texgraph watch: serving " << a.graph << " at http://" << a.host << ":" << port << "/"
              << std::endl;
    server.listen_after_bind();
    // Stopped (a signal, or the server failed): the other threads end too.
    trigger.stop();
    const uint64_t one = 1;
    [[maybe_unused]] ssize_t n = write(stop_fd, &one, sizeof one);
    worker.join();
    watcher.join();
    exiting = true;
    if (signal_thread.joinable()) {
        pthread_kill(signal_thread.native_handle(), SIGTERM);  // sigwait returns; nothing is printed twice
        signal_thread.join();
    }
    close(stop_fd);
    return kExitOk;
}

}  // namespace

Run add_watch_command(CLI::App& app) {
    auto args = std::make_shared<WatchArgs>();
    auto* cmd =
        app.add_subcommand("watch", "Serve a live page of a graph that bakes again when its files change");
    cmd->add_option("graph", args->graph, "Graph file (JSON)")->required();
    cmd->add_option("--port", args->port, "Port to serve on (default 8765; 0: any free port, printed)")
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--size", args->size, "Size of the outputs and of a node shown large (default 512)")
        ->check(CLI::Range(16, 4096));
    cmd->add_option("--host", args->host,
                    "Address to listen on (default 127.0.0.1; any other serves the page to other machines)");
    cmd->add_option("--mesh", args->mesh,
                    "Mesh of the material view: sphere, cube, plane, torus or an OBJ file");
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    return [args] { return run_watch(*args); };
}

}  // namespace texgraph::cli
