// `texgraph watch` through its HTTP API: the real binary on a free port, fetched with
// cpp-httplib's client while the test edits the graph file (a field change, a syntax error,
// the fix), sets parameters from the "page" and writes them as defaults, and stops it.
// Waits are bounded (a server that never answers fails the test) but nothing is timed.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "test_util.hpp"
// Last: with zlib support it includes zlib.h, whose z_const macro breaks graph/eval.hpp.
#include <httplib.h>

extern char** environ;

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::contains;
using test::quote;

const char* const kGraph = R"({"texgraph": 1,
  "parameters": {"freq": {"type": "float", "default": 4, "min": 1, "max": 16}},
  "nodes": {
    "base": {"type": "perlin", "frequency": "$freq", "seed": 3},
    "turb": {"type": "turbulence", "input": "base", "octaves": 3},
    "tint": {"type": "ramp", "input": "turb", "stops": [[0, [0.1, 0.2, 0.3]], [1, [0.9, 0.8, 0.7]]]}
  },
  "outputs": {"albedo": {"node": "tint", "color_space": "srgb"}, "height": "turb"}}
)";

/// `texgraph watch` running in the background, stopped with SIGTERM by stop() or at the end.
class WatchProcess {
public:
    WatchProcess(const fs::path& graph, const fs::path& log, const std::string& flags) : m_log(log) {
        const std::string cmd = "exec " + quote(test::texgraph_binary()) + " watch " + quote(graph.string()) +
                                " --port 0 " + flags + " > " + quote(log.string()) + " 2>&1";
        const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
        EXPECT_EQ(posix_spawn(&m_pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
    }
    ~WatchProcess() { stop(); }
    /// The port it prints once it listens; 0 if it does not within a minute.
    int port() {
        for (int i = 0; i < 600; ++i) {
            const std::string out = test::read_file(m_log);
            const size_t at = out.find("http://127.0.0.1:");
            if (at != std::string::npos && out.find('/', at + 17) != std::string::npos)
                return std::stoi(out.substr(at + 17));
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        return 0;
    }
    /// SIGTERM (or `sig`); its exit status (-1 if killed by a signal).
    int stop(int sig = SIGTERM) {
        if (m_pid <= 0) return m_status;
        kill(m_pid, sig);
        int status = 0;
        waitpid(m_pid, &status, 0);
        m_pid = -1;
        m_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        return m_status;
    }

private:
    fs::path m_log;
    pid_t m_pid = -1;
    int m_status = -1;
};

/// The state once its version is past `after` and the bake reached pass `pass` (or it has errors).
json state_after(httplib::Client& c, uint64_t after, const std::string& pass = "full") {
    for (int i = 0; i < 60; ++i) {
        auto r = c.Get(("/api/state?after=" + std::to_string(after)).c_str());
        if (!r || r->status != 200) return json();
        json s = json::parse(r->body);
        if (s["version"].get<uint64_t>() > after && (!s["ok"].get<bool>() || s["pass"] == pass)) return s;
        if (s["version"].get<uint64_t>() > after) after = s["version"].get<uint64_t>();
    }
    return json();
}

struct Pixels {
    int width = 0, height = 0, channels = 0;
    std::vector<float> data;
};

Pixels fetch_image(httplib::Client& c, const std::string& path) {
    Pixels p;
    auto r = c.Get(path.c_str());
    if (!r || r->status != 200) return p;
    p.width = std::stoi(r->get_header_value("X-Width"));
    p.height = std::stoi(r->get_header_value("X-Height"));
    p.channels = std::stoi(r->get_header_value("X-Channels"));
    p.data.resize(r->body.size() / sizeof(float));
    std::memcpy(p.data.data(), r->body.data(), p.data.size() * sizeof(float));
    return p;
}

const json* node_of(const json& state, const std::string& id) {
    for (const auto& n : state["nodes"])
        if (n["id"] == id) return &n;
    return nullptr;
}

TEST(CliWatch, ServesRebakesOnSaveShowsErrorsAndKeepsTheLastGoodResult) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "g.json";
    test::write_file(graph, kGraph);
    WatchProcess watch(graph, dir.parent_path() / (dir.filename().string() + ".log"),
                       "--size 128 --threads 2");
    const int port = watch.port();
    ASSERT_GT(port, 0) << test::read_file(dir.parent_path() / (dir.filename().string() + ".log"));
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30, 0);

    // The page, then the first full bake.
    auto page = c.Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_TRUE(contains(page->body, "<script src=\"/app.js\">"));
    json s = state_after(c, 0);
    ASSERT_TRUE(s.is_object());
    ASSERT_TRUE(s["ok"].get<bool>()) << s.dump(2);
    ASSERT_EQ(s["nodes"].size(), 3u);
    EXPECT_EQ(node_of(s, "turb")->at("inputs"), json::array({"base"}));
    EXPECT_EQ(s["outputs"][0]["name"], "albedo");
    EXPECT_EQ(s["parameters"][0]["name"], "freq");
    EXPECT_EQ(s["stats"]["nodes_baked"], 3);

    // A node's thumbnail holds the values `bake --node` writes at that size.
    const Pixels thumb = fetch_image(c, "/api/node/turb");
    ASSERT_EQ(thumb.width, 64);
    const auto baked =
        test::run_command(quote(test::texgraph_binary()) + " bake " + quote(graph.string()) +
                          " --node turb --size 64 --bit-depth float -q -o " +
                          quote((dir.parent_path() / (dir.filename().string() + ".exr")).string()));
    ASSERT_EQ(baked, 0);
    std::string error;
    const auto ref = read_image((dir.parent_path() / (dir.filename().string() + ".exr")).string(), error);
    ASSERT_TRUE(ref) << error;
    ASSERT_EQ(ref->size(), thumb.data.size());
    for (size_t i = 0; i < thumb.data.size(); ++i) ASSERT_EQ(ref->data()[i], thumb.data[i]) << i;
    const Pixels albedo = fetch_image(c, "/api/output/albedo");
    EXPECT_EQ(albedo.width, 128);
    EXPECT_EQ(albedo.channels, 3);
    const Pixels large = fetch_image(c, "/api/node/base?full=1");
    EXPECT_EQ(large.width, 128);

    // A field change: tint is baked again, base and turb are not.
    std::string text = kGraph;
    text.replace(text.find("0.9, 0.8, 0.7"), 13, "0.5, 0.8, 0.2");
    test::write_file(graph, text);
    s = state_after(c, s["version"]);
    ASSERT_TRUE(s["ok"].get<bool>()) << s.dump(2);
    EXPECT_EQ(s["stats"]["nodes_baked"], 1);
    EXPECT_EQ(s["stats"]["nodes_reused"], 2);
    const Pixels albedo2 = fetch_image(c, "/api/output/albedo");
    ASSERT_EQ(albedo2.data.size(), albedo.data.size());
    EXPECT_NE(albedo2.data, albedo.data);

    // A syntax error: located as `texgraph validate` prints it; the last good images stay.
    std::string broken = text;
    broken.replace(broken.find("\"octaves\": 3"), 12, "\"octaves\": 3,,");
    test::write_file(graph, broken);
    s = state_after(c, s["version"]);
    ASSERT_TRUE(s.is_object());
    EXPECT_FALSE(s["ok"].get<bool>());
    std::string validate;
    EXPECT_EQ(
        test::run_command(quote(test::texgraph_binary()) + " validate " + quote(graph.string()), &validate),
        2);
    ASSERT_EQ(s["diagnostics"].size(), 1u) << s.dump(2);
    const std::string line = s["diagnostics"][0];
    EXPECT_TRUE(contains(validate, line)) << validate << "\n" << line;
    EXPECT_TRUE(contains(line, graph.string() + ":5:")) << line;
    EXPECT_EQ(fetch_image(c, "/api/output/albedo").data, albedo2.data);

    // The fix.
    test::write_file(graph, text);
    s = state_after(c, s["version"]);
    ASSERT_TRUE(s["ok"].get<bool>()) << s.dump(2);
    EXPECT_TRUE(s["diagnostics"].empty());

    // A parameter from the page: a bake with the override, the file untouched; then written.
    const std::string before = node_of(s, "base")->at("key");
    auto set = c.Post("/api/parameters", R"({"freq": 8})", "application/json");
    ASSERT_TRUE(set);
    EXPECT_EQ(set->status, 200);
    s = state_after(c, s["version"]);
    EXPECT_NE(node_of(s, "base")->at("key"), before);
    EXPECT_EQ(s["parameters"][0]["value"], 8);
    EXPECT_EQ(test::read_file(graph), text);
    auto bad = c.Post("/api/parameters", R"({"nope": 1})", "application/json");
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, 400);
    EXPECT_TRUE(contains(bad->body, "no parameter 'nope'"));
    // A value outside its parameter's range is no default: nothing is written.
    ASSERT_TRUE(c.Post("/api/parameters", R"({"freq": 99})", "application/json"));
    auto refused = c.Post("/api/save", "", "application/json");
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400);
    EXPECT_TRUE(contains(refused->body, "freq=99")) << refused->body;
    EXPECT_TRUE(contains(refused->body, "nothing was written")) << refused->body;
    EXPECT_EQ(test::read_file(graph), text);
    ASSERT_TRUE(c.Post("/api/parameters", R"({"freq": 8})", "application/json"));
    auto save = c.Post("/api/save", "", "application/json");
    ASSERT_TRUE(save);
    EXPECT_EQ(save->status, 200) << save->body;
    std::string expected = text;
    expected.replace(expected.find("\"default\": 4"), 12, "\"default\": 8");
    EXPECT_EQ(test::read_file(graph), expected);

    // Only its own renders: no file by a request's path, bounded bodies.
    auto traversal = c.Get("/api/node/..%2F..%2Fetc%2Fpasswd");
    ASSERT_TRUE(traversal);
    EXPECT_NE(traversal->status, 200);
    auto other = c.Get("/g.json");
    ASSERT_TRUE(other);
    EXPECT_EQ(other->status, 404);
    auto big = c.Post("/api/parameters", std::string(200000, ' '), "application/json");
    ASSERT_TRUE(big);
    EXPECT_EQ(big->status, 413);
    auto preview = c.Get("/api/preview?w=32&h=24");
    ASSERT_TRUE(preview);
    EXPECT_EQ(preview->status, 200);
    EXPECT_EQ(preview->body.size(), 32u * 24u * 4u);
    // Bounded rate: a client that floods it is answered 429 (400 requests a second, all clients
    // together), and served again once it stops. Not timed: it floods until the first 429.
    int status = 0, sent = 0;
    for (; sent < 20000 && status != 429; ++sent) {
        auto r = c.Get("/style.css");
        ASSERT_TRUE(r);
        status = r->status;
    }
    EXPECT_EQ(status, 429) << "no 429 after " << sent << " requests";
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    auto again = c.Get("/style.css");
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 200);

    // SIGTERM: exit 0, and no file of its own left.
    EXPECT_EQ(watch.stop(), 0);
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"g.json"});
}

// The rock sample bakes within the per-point bound of evaluations, but not with each of its
// 56 nodes an output of its own (9531 evaluations per point): its thumbnails, 64^2 against the
// full pass's 128^2, may cost four times the bound per point, and are all baked.
TEST(CliWatch, ThumbnailsOfAGraphWhoseNodesTogetherPassTheBound) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "rock.json";
    fs::copy_file(test::source_dir() + "/samples/rock.json", graph);
    const fs::path log = dir.parent_path() / (dir.filename().string() + ".log");
    WatchProcess watch(graph, log, "--size 128 --threads 2");
    const int port = watch.port();
    ASSERT_GT(port, 0) << test::read_file(log);
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(60, 0);
    const json s = state_after(c, 0);
    ASSERT_TRUE(s.is_object());
    ASSERT_TRUE(s["ok"].get<bool>()) << s.dump(2);
    ASSERT_GT(s["nodes"].size(), 50u);
    EXPECT_EQ(s["stats"]["nodes_baked"], s["nodes"].size());
    const std::string last = s["nodes"].back()["id"];
    EXPECT_EQ(fetch_image(c, "/api/node/" + last).width, 64) << last;
}

TEST(CliWatch, FollowsSubGraphFilesAlsoWhileTheyAreBroken) {
    const fs::path dir = test::temp_dir();
    const char* const inner = R"({"texgraph": 1, "nodes": {"n": {"type": "perlin", "frequency": 4}},
  "outputs": {"height": "n"}})";
    test::write_file(dir / "inner.json", inner);
    test::write_file(dir / "g.json", R"({"texgraph": 1,
  "nodes": {"sub": {"type": "graph", "path": "inner.json"}, "lift": {"type": "add", "a": "sub", "b": 0.5}},
  "outputs": {"height": "lift"}})");
    const fs::path log = dir.parent_path() / (dir.filename().string() + ".log");
    WatchProcess watch(dir / "g.json", log, "--size 64 --threads 2");
    const int port = watch.port();
    ASSERT_GT(port, 0) << test::read_file(log);
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30, 0);
    json s = state_after(c, 0);
    ASSERT_TRUE(s.is_object() && s["ok"].get<bool>()) << s.dump(2);
    const json key = node_of(s, "sub")->at("key");
    EXPECT_EQ(fetch_image(c, "/api/node/sub").width, 64);  // its first output
    // Broken, then fixed with another frequency: both seen, though the graph itself is unchanged.
    test::write_file(dir / "inner.json", std::string(inner) + ",,");
    s = state_after(c, s["version"]);
    ASSERT_TRUE(s.is_object());
    EXPECT_FALSE(s["ok"].get<bool>());
    std::string fixed = inner;
    fixed.replace(fixed.find("\"frequency\": 4"), 14, "\"frequency\": 8");
    test::write_file(dir / "inner.json", fixed);
    s = state_after(c, s["version"]);
    ASSERT_TRUE(s.is_object() && s["ok"].get<bool>()) << s.dump(2);
    EXPECT_NE(node_of(s, "sub")->at("key"), key);
    EXPECT_EQ(watch.stop(SIGINT), 0);  // Ctrl-C, as SIGTERM: a clean exit
}

TEST(CliWatch, BadArgumentsExitTwo) {
    std::string out;
    EXPECT_EQ(test::run_command(quote(test::texgraph_binary()) + " watch /nonexistent/g.json --port 0", &out),
              2);
    EXPECT_TRUE(contains(out, "/nonexistent/g.json: no such file")) << out;
    EXPECT_EQ(
        test::run_command(quote(test::texgraph_binary()) + " watch " +
                              quote(test::source_dir() + "/samples/marble.json") + " --mesh /nonexistent.obj",
                          &out),
        2);
    EXPECT_TRUE(contains(out, "--mesh:")) << out;
}

}  // namespace
}  // namespace texgraph
