#pragma once
// The state behind `texgraph watch`: one graph file, compiled and baked again whenever it (or a
// file it reads) changes or the page sets parameters, with every result the page shows.
//
// Common principles:
// - rebuild() reads, compiles and bakes on the caller's thread (the command's one worker);
//   every other member may be called from any thread (the HTTP server's) at any time. Results
//   are immutable images shared by pointer: a reader never sees a half-made one.
// - The file's diagnostics are kept as `texgraph bake` prints them (FILE:LINE:COLUMN: error:
//   node 'n' (type): field 'f' ...). While the file has errors the last good results stay.
// - Results are cached by node and parameters: a node's key is its own JSON, the keys of the
//   nodes it connects, the values of the parameters it refers to ("$name"), the graph's seed
//   and tiling, and the stamps of the files it names. A node whose key did not change is not
//   baked again; neither is a declared output whose node's key did not.
// - Two passes: small images first (node thumbnails and the outputs at `low` size, then
//   version() moves on), then the outputs at full size (version() moves on again).
// - Nothing here writes a file except save_defaults(), under a temporary name renamed over the
//   graph file.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graph/parameters.hpp"
#include "graph/program.hpp"
#include "image/image.hpp"

namespace texgraph::cli {

struct WatchOptions {
    std::string graph;  // the graph file, as given
    int size = 512;     // full size of the outputs and of a node shown large
    int thumb = 64;     // node thumbnails
    int low = 128;      // the outputs' first pass
    std::string mesh = "sphere";
    int threads = 0;
};

/// One image the page shows: linear floats (1, 3 or 4 channels), and whether its channels are
/// colours to show sRGB-encoded.
struct WatchImage {
    std::shared_ptr<const Image> image;
    bool srgb = false;
};

class WatchSession {
public:
    explicit WatchSession(WatchOptions options);

    /// Reads the file, compiles it with the page's parameter values and bakes what changed.
    /// Throws nothing: a failure is kept as the state's errors. `seen`: when the change it
    /// answers was seen (the state's "latency_seconds" counts from it to the full pass).
    void rebuild(std::chrono::steady_clock::time_point seen = std::chrono::steady_clock::now());

    /// The page's view: {"version", "pass", "graph", "ok", "diagnostics": [lines],
    /// "nodes": [{"id", "type", "inputs": [ids], "key"}], "outputs": [{"name", "kind",
    /// "channels", "srgb"}], "parameters": [...], "overrides": {...}, "size", "stats": {"nodes_baked",
    /// "nodes_reused", "seconds" (the rebuild), "latency_seconds" (from the change seen to the full pass)}}.
    nlohmann::json state() const;
    uint64_t version() const;
    /// Whether the last rebuild is done: its full pass published, or its errors.
    bool settled() const;
    /// Waits until version() > `seen` or `timeout` passes; the version then.
    uint64_t wait_newer(uint64_t seen, std::chrono::milliseconds timeout) const;

    /// A node's thumbnail (or, `full`, its result at full size, baked now if needed), or a
    /// declared output's or packed image's (`output`; full size once the second pass is done,
    /// else the first pass's). nullopt for a name it does not know.
    std::optional<WatchImage> node_image(const std::string& id, bool full);
    std::optional<WatchImage> output_image(const std::string& name) const;

    /// The material on the mesh, turned by `yaw` and `pitch` (radians), as `texgraph preview`
    /// draws it (pbr for a graph with roughness or metallic, else phong with the first
    /// output): RGBA, linear. nullopt before the first good compile.
    std::optional<Image> preview(float yaw, float pitch, int width, int height);

    /// Replaces the page's parameter values ({"name": value}); rebuild() uses them. "" or why
    /// not (a name that is no parameter, a value that is no number, text, bool or [r,g,b]).
    std::string set_overrides(const nlohmann::json& values);
    /// Writes the page's values into the file's "parameters" defaults (and "seed"), changing
    /// only those values' text; the page's values are then cleared. "" or why not.
    std::string save_defaults();

    /// The files whose changes call for a rebuild: the graph and every file it reads (as of the
    /// last good compile).
    std::vector<std::string> watched_files() const;
    /// Whether any file in the folders of watched_files() calls for one: while the graph has
    /// errors (a sub-graph file it cannot read yet may be the one to fix).
    bool watch_whole_folders() const;

private:
    struct Cached {
        std::string key;
        std::shared_ptr<const Image> image;
    };
    struct OutputEntry {
        std::string name, kind;  // "output" or "pack"
        bool srgb = false;
        int channels = 1;
        std::shared_ptr<const Image> low, full;
    };
    void publish_errors(std::vector<std::string> lines);

    WatchOptions m_options;
    mutable std::mutex m_mutex;
    mutable std::condition_variable m_changed;
    uint64_t m_version = 0;
    std::string m_pass = "none";
    bool m_ok = false;
    std::vector<std::string> m_diagnostics;
    std::vector<ParameterOverride> m_overrides;
    nlohmann::json m_nodes = nlohmann::json::array(), m_parameters = nlohmann::json::array();
    std::shared_ptr<const Program> m_program;        // the file's outputs
    std::shared_ptr<const Program> m_node_program;   // one output per node
    std::map<std::string, std::string> m_node_keys;  // of the last good compile
    std::map<std::string, Cached> m_thumbs, m_full_nodes, m_full_outputs, m_low_outputs;
    std::vector<OutputEntry> m_outputs;
    std::vector<std::string> m_watched;
    std::mutex m_bake_mutex;  // on-demand bakes of large node images, one at a time
    size_t m_nodes_baked = 0, m_nodes_reused = 0;
    double m_last_seconds = 0.0, m_latency_seconds = 0.0;
};

}  // namespace texgraph::cli
