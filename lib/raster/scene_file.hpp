#pragma once
// Preview settings and scene files: everything `texgraph preview` takes, as one struct that
// the command-line flags and a scene JSON file (`--scene scene.json`) both fill.
//
// Common principles:
// - One table (scene_fields()) names every setting once: its JSON field, its flag, its kind,
//   its range or choices and its help. The CLI builds its flags from the table, the scene
//   parser checks fields against it, and "flags override the file" copies exactly the
//   settings whose flags were given. A field is its flag without the dashes, '-' -> '_'
//   (`--shadow-res` is "shadow_res"); `-o, --output-path` is "output", so `--output` (the
//   graph output to show) is "graph_output".
// - A scene file is a JSON object of those fields, all optional. Paths (mesh files,
//   textures, graphs, maps, the environment, the output) are relative to the folder of the
//   scene file. Vectors are arrays [x, y, z]; the size is "WxH" or [W, H].
// - Every problem is reported, each with file:line:column and the field: unknown fields
//   (with a suggestion), wrong types, values out of range, unknown choices, conflicting
//   fields. Parsing never throws and never touches the files the scene names.

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "graph/diagnostics.hpp"

namespace texgraph {

/// The most pixels a preview frame (or a turntable's contact sheet) may have: 64 M.
inline constexpr double kMaxPreviewPixels = double(size_t{1} << 26);
/// The largest scene file read (bytes).
inline constexpr size_t kMaxSceneFileBytes = size_t{1} << 20;

/// Every setting of a preview. Vectors and the size are kept in their flag spelling
/// ("x,y,z", "WxH"); the CLI parses them after the file and the flags are merged.
struct PreviewSettings {
    std::string mesh, texture, graph, normal_map, height_map, env_cube, env_sphere, output;
    bool solid = false, shadows = false, no_perspective_correct = false, ground = false;
    std::optional<double> bump, displace;
    double reflect = 0.0;
    std::string graph_output;
    double roughness = 0.5, metallic = 0.0, light_intensity = 1.0;
    std::string shading = "auto", texture_mode = "modulate", filter = "trilinear", wrap = "repeat";
    std::string subdivide_scheme = "midpoint";
    std::string camera_pos, camera_target, light_dir, size;
    double fov = 40.0;
    double ka = 0.15, kd = 0.85, ks = 0.25, shininess = 32.0;
    double shadow_bias = 1.0, shadow_slope_bias = 1.0;
    int shadow_res = 2048, pcf = 3, texture_size = 1024, threads = 0, anisotropy = 1, turntable = 0;
    int subdivide = 0;
};

enum class SceneFieldKind {
    Mesh,            // "sphere", "cube", "plane", "torus" or an OBJ path
    Path,            // a file path
    CubePattern,     // a path with {face}
    Name,            // a non-empty string kept as it is (a graph output's name)
    Choice,          // one of `choices`
    Flag,            // true or false
    Integer,         // an integer in [min, max]
    Number,          // a number in [min, max]
    OptionalNumber,  // a number in [min, max]; unset by default
    Vector3,         // [x, y, z], finite, magnitudes at most 1e18
    Size,            // "WxH" or [W, H], sides in [1, kMaxRasterSide], at most kMaxPreviewPixels
};

struct SceneField {
    using Member =
        std::variant<std::string PreviewSettings::*, bool PreviewSettings::*, int PreviewSettings::*,
                     double PreviewSettings::*, std::optional<double> PreviewSettings::*>;
    const char* key;   // JSON field
    const char* flag;  // CLI flag names, as CLI11 spells them ("--fov", "-o,--output-path")
    SceneFieldKind kind;
    Member member;
    const char* help;
    double min = 0.0, max = 0.0;            // Integer, Number, OptionalNumber
    std::vector<std::string> choices = {};  // Choice
};

/// Every preview setting, in the order `texgraph preview --help` lists them.
const std::vector<SceneField>& scene_fields();

/// Copies setting `field` from `from` into `to`.
void copy_setting(const SceneField& field, const PreviewSettings& from, PreviewSettings& to);

/// Parses a scene file's text (named `path` in messages; relative paths in it are resolved
/// against path's folder) on top of the defaults. Returns nullopt when `diags` has errors.
std::optional<PreviewSettings> parse_scene(std::string_view text, const std::string& path,
                                           Diagnostics& diags);

/// Reads and parses the scene file at `path` (at most kMaxSceneFileBytes).
std::optional<PreviewSettings> load_scene(const std::string& path, Diagnostics& diags);

}  // namespace texgraph
