#include "raster/scene_file.hpp"

#include <cmath>
#include <filesystem>

#include "file/read_file.hpp"
#include "graph/json.hpp"
#include "graph/json_checks.hpp"
#include "raster/raster.hpp"

namespace texgraph {

namespace {

using K = SceneFieldKind;
using P = PreviewSettings;

std::string range_text(double lo, double hi) {
    return "[" + json_number_text(lo) + ", " + json_number_text(hi) + "]";
}

bool is_primitive(const std::string& s) {
    return s == "sphere" || s == "cube" || s == "plane" || s == "torus";
}

// A path in the scene file, made relative to the current folder: the scene's folder joined
// with it (absolute paths stay as they are).
std::string resolve(const std::string& scene_path, const std::string& value) {
    const std::filesystem::path p(value);
    if (p.is_absolute()) return value;
    const std::filesystem::path dir = std::filesystem::path(scene_path).parent_path();
    return dir.empty() ? value : (dir / p).lexically_normal().string();
}

class SceneParser {
public:
    SceneParser(const std::string& path, Diagnostics& diags) : m_path(path), m_diags(diags) {}

    void field(const SceneField& f, const JsonValue& v, PreviewSettings& s) {
        switch (f.kind) {
            case K::Mesh:
            case K::Path:
            case K::CubePattern: {
                if (!v.is_string() || v.string.empty()) {
                    error(v.loc, f.key,
                          std::string("must be a non-empty string (") +
                              (f.kind == K::Mesh ? "sphere, cube, plane, torus or an OBJ path"
                                                 : "a path relative to the scene file") +
                              "), got " + v.describe());
                    return;
                }
                if (f.kind == K::CubePattern && v.string.find("{face}") == std::string::npos) {
                    error(v.loc, f.key,
                          "must contain {face} (replaced by px nx py ny pz nz), got " + v.describe());
                    return;
                }
                if (v.string.find('\0') != std::string::npos) {
                    error(v.loc, f.key, "must not contain a NUL character");
                    return;
                }
                const bool keep = f.kind == K::Mesh && is_primitive(v.string);
                s.*std::get<std::string P::*>(f.member) = keep ? v.string : resolve(m_path, v.string);
                return;
            }
            case K::Name:
                if (!v.is_string() || v.string.empty() || v.string.find('\0') != std::string::npos) {
                    error(v.loc, f.key, "must be a non-empty name, got " + v.describe());
                    return;
                }
                s.*std::get<std::string P::*>(f.member) = v.string;
                return;
            case K::Choice:
                for (const auto& c : f.choices)
                    if (v.is_string() && v.string == c) {
                        s.*std::get<std::string P::*>(f.member) = c;
                        return;
                    }
                error(v.loc, f.key,
                      "must be one of " + quoted_list(f.choices) + ", got " + v.describe() +
                          (v.is_string() ? did_you_mean(v.string, f.choices) : ""));
                return;
            case K::Flag:
                if (!v.is_bool()) {
                    error(v.loc, f.key, "must be true or false, got " + v.describe());
                    return;
                }
                s.*std::get<bool P::*>(f.member) = v.boolean;
                return;
            case K::Integer:
                if (!is_json_integer(v, f.min, f.max)) {
                    error(v.loc, f.key,
                          "must be an integer in " + range_text(f.min, f.max) + ", got " + v.describe());
                    return;
                }
                s.*std::get<int P::*>(f.member) = static_cast<int>(v.number);
                return;
            case K::Number:
            case K::OptionalNumber:
                if (!v.is_number() || !(v.number >= f.min && v.number <= f.max)) {
                    error(v.loc, f.key,
                          "must be a number in " + range_text(f.min, f.max) + ", got " + v.describe());
                    return;
                }
                if (f.kind == K::Number)
                    s.*std::get<double P::*>(f.member) = v.number;
                else
                    s.*std::get<std::optional<double> P::*>(f.member) = v.number;
                return;
            case K::Vector3: {
                bool ok = v.is_array() && v.items.size() == 3;
                for (size_t i = 0; ok && i < 3; ++i)
                    ok = v.items[i].is_number() && std::abs(v.items[i].number) <= 1e18;
                if (!ok) {
                    error(
                        v.loc, f.key,
                        "must be an array of three numbers [x, y, z] (each at most 1e18 in magnitude), got " +
                            (v.is_array() ? "an array of " + std::to_string(v.items.size()) + " values"
                                          : v.describe()));
                    return;
                }
                if (std::string_view(f.key) == "light_dir" && v.items[0].number == 0.0 &&
                    v.items[1].number == 0.0 && v.items[2].number == 0.0) {
                    error(v.loc, f.key, "must not be the zero vector");
                    return;
                }
                // The flag's spelling, with each number's shortest exact form, so the value
                // parses back to the same bits.
                s.*std::get<std::string P::*>(f.member) = json_number_text(v.items[0].number) + "," +
                                                          json_number_text(v.items[1].number) + "," +
                                                          json_number_text(v.items[2].number);
                return;
            }
            case K::Size: {
                double w = 0, h = 0;
                bool ok = false;
                if (v.is_array() && v.items.size() == 2 && v.items[0].is_number() && v.items[1].is_number() &&
                    v.items[0].integral && v.items[1].integral) {
                    w = v.items[0].number, h = v.items[1].number;
                    ok = true;
                } else if (v.is_string()) {
                    const auto x = v.string.find('x');
                    auto side = [](std::string_view t, double& out) {
                        if (t.empty() || t.size() > 6 ||
                            t.find_first_not_of("0123456789") != std::string_view::npos)
                            return false;
                        out = std::stod(std::string(t));
                        return true;
                    };
                    ok = x != std::string::npos && side(std::string_view(v.string).substr(0, x), w) &&
                         side(std::string_view(v.string).substr(x + 1), h);
                }
                const double hi = kMaxRasterSide;
                if (!ok || w < 1 || h < 1 || w > hi || h > hi) {
                    error(v.loc, f.key,
                          "must be \"WxH\" or [W, H] with each side an integer in [1, " +
                              json_number_text(hi) + "], got " + v.describe());
                    return;
                }
                if (w * h > kMaxPreviewPixels) {
                    error(v.loc, f.key, "is more than the 64 M pixels a frame may have, got " + v.describe());
                    return;
                }
                s.*std::get<std::string P::*>(f.member) = json_number_text(w) + "x" + json_number_text(h);
                return;
            }
        }
    }

    void error(SourceLoc loc, const std::string& field, std::string message) {
        m_diags.add({Severity::Error, loc, {}, {}, field, std::move(message), {}});
    }

private:
    const std::string& m_path;
    Diagnostics& m_diags;
};

}  // namespace

const std::vector<SceneField>& scene_fields() {
    static const std::vector<SceneField> fields = {
        {"mesh", "--mesh", K::Mesh, &P::mesh, "sphere, cube, plane, torus or FILE.obj"},
        {"texture", "--texture", K::Path, &P::texture, "Colour texture image (sRGB files are decoded)"},
        {"graph", "--graph", K::Path, &P::graph,
         "A graph file: its material outputs by role with --shading pbr, else its first output (or "
         "--output), "
         "baked (or live with --solid)"},
        {"graph_output", "--output", K::Name, &P::graph_output,
         "The graph output to show (unlit by default) instead of the material"},
        {"solid", "--solid", K::Flag, &P::solid, "Evaluate the graph live at each fragment's 3D position"},
        {"texture_size", "--texture-size", K::Integer, &P::texture_size,
         "Bake size of a --graph 2D texture (default 1024)", 1, 4096},
        {"normal_map", "--normal-map", K::Path, &P::normal_map, "Tangent-space normal map (OpenGL, +Y up)"},
        {"height_map", "--height-map", K::Path, &P::height_map, "Height map for --bump or --displace"},
        {"bump", "--bump", K::OptionalNumber, &P::bump, "Bump mapping: slope scale of the height map", -1e6,
         1e6},
        {"displace", "--displace", K::OptionalNumber, &P::displace,
         "Displacement: subdivide, move vertices by S * height", -1e6, 1e6},
        {"subdivide", "--subdivide", K::Integer, &P::subdivide,
         "Subdivide the mesh N times before drawing (default 0; --displace subdivides on its own)", 0, 8},
        {"subdivide_scheme",
         "--subdivide-scheme",
         K::Choice,
         &P::subdivide_scheme,
         "Subdivision of --subdivide and --displace: loop or midpoint (default midpoint)",
         0,
         0,
         {"loop", "midpoint"}},
        {"shading",
         "--shading",
         K::Choice,
         &P::shading,
         "auto, unlit, phong or pbr (default auto: pbr for a graph with a roughness or metallic output, "
         "unlit with --output, else phong)",
         0,
         0,
         {"auto", "unlit", "phong", "pbr"}},
        {"roughness", "--roughness", K::Number, &P::roughness,
         "pbr: perceptual roughness where the graph has no roughness output (default 0.5)", 0.0, 1.0},
        {"metallic", "--metallic", K::Number, &P::metallic,
         "pbr: metalness where the graph has no metallic output (default 0)", 0.0, 1.0},
        {"light_intensity", "--light-intensity", K::Number, &P::light_intensity,
         "pbr: the directional light's strength, what a white diffuse surface facing it reflects (default 1)",
         0.0, 1e6},
        {"texture_mode",
         "--texture-mode",
         K::Choice,
         &P::texture_mode,
         "replace or modulate (default modulate)",
         0,
         0,
         {"replace", "modulate"}},
        {"filter",
         "--filter",
         K::Choice,
         &P::filter,
         "nearest, bilinear or trilinear (default trilinear)",
         0,
         0,
         {"nearest", "bilinear", "trilinear"}},
        {"anisotropy", "--anisotropy", K::Integer, &P::anisotropy,
         "Anisotropic filtering: at most N samples along the footprint (default 1: off)", 1, 16},
        {"wrap",
         "--wrap",
         K::Choice,
         &P::wrap,
         "repeat, clamp or mirror (default repeat)",
         0,
         0,
         {"repeat", "clamp", "mirror"}},
        {"camera_pos", "--camera-pos", K::Vector3, &P::camera_pos,
         "Eye position x,y,z (default: framing the mesh)"},
        {"camera_target", "--camera-target", K::Vector3, &P::camera_target,
         "Point looked at x,y,z (default: the mesh's centre)"},
        {"fov", "--fov", K::Number, &P::fov, "Vertical field of view in degrees (default 40)", 0.01, 179.0},
        {"light_dir", "--light-dir", K::Vector3, &P::light_dir,
         "Direction the light travels x,y,z (default -0.4,-1,-0.6)"},
        {"shadows", "--shadows", K::Flag, &P::shadows, "Shadow mapping"},
        {"shadow_res", "--shadow-res", K::Integer, &P::shadow_res, "Shadow map resolution (default 2048)", 16,
         8192},
        {"pcf", "--pcf", K::Integer, &P::pcf, "Percentage-closer filter kernel side, odd (default 3)", 1, 15},
        {"shadow_bias", "--shadow-bias", K::Number, &P::shadow_bias,
         "Constant shadow bias in shadow-map texels (default 1)", 0.0, 1000.0},
        {"shadow_slope_bias", "--shadow-slope-bias", K::Number, &P::shadow_slope_bias,
         "Slope-scaled shadow bias in texels per tan(angle) (default 1)", 0.0, 1000.0},
        {"ground", "--ground", K::Flag, &P::ground,
         "A ground plane under the mesh (grey, untextured; receives --shadows)"},
        {"env_cube", "--env-cube", K::CubePattern, &P::env_cube,
         "Cube map faces: a path with {face} (px nx py ny pz nz)"},
        {"env_sphere", "--env-sphere", K::Path, &P::env_sphere, "Sphere map image"},
        {"reflect", "--reflect", K::Number, &P::reflect, "Reflection of the environment, 0..1 (default 0)",
         0.0, 1.0},
        {"ka", "--ka", K::Number, &P::ka, "Ambient coefficient (default 0.15)", 0.0, 100.0},
        {"kd", "--kd", K::Number, &P::kd, "Diffuse coefficient (default 0.85)", 0.0, 100.0},
        {"ks", "--ks", K::Number, &P::ks, "Specular coefficient (default 0.25)", 0.0, 100.0},
        {"shininess", "--shininess", K::Number, &P::shininess, "Specular exponent (default 32)", 0.0,
         10000.0},
        {"no_perspective_correct", "--no-perspective-correct", K::Flag, &P::no_perspective_correct,
         "Interpolate in screen space (shows the artifact the correction removes)"},
        {"turntable", "--turntable", K::Integer, &P::turntable,
         "Write N frames around the object (name.000.png ...) and their contact sheet at -o (0: one frame)",
         0, 360},
        {"size", "--size", K::Size, &P::size, "Frame size WxH"},
        {"output", "-o,--output-path", K::Path, &P::output,
         "Output image: .png (sRGB 8-bit) or .exr (linear float)"},
        {"threads", "--threads", K::Integer, &P::threads, "Worker threads (default: all cores)", 0, 1024},
    };
    return fields;
}

void copy_setting(const SceneField& field, const PreviewSettings& from, PreviewSettings& to) {
    std::visit([&](auto member) { to.*member = from.*member; }, field.member);
}

std::optional<PreviewSettings> parse_scene(std::string_view text, const std::string& path,
                                           Diagnostics& diags) {
    JsonError err;
    const auto doc = parse_json(text, err);
    if (!doc) {
        diags.error(err.loc, err.message);
        return std::nullopt;
    }
    if (!doc->is_object()) {
        diags.error(doc->loc,
                    "a scene file must be a JSON object of preview settings, got " + doc->describe());
        return std::nullopt;
    }
    SceneParser parser(path, diags);
    PreviewSettings s;
    std::vector<std::string> keys;
    for (const auto& f : scene_fields()) keys.emplace_back(f.key);
    for (const auto& m : doc->members) {
        const SceneField* field = nullptr;
        for (const auto& f : scene_fields())
            if (m.key == f.key) field = &f;
        if (!field) {
            parser.error(m.key_loc, m.key.size() > 64 ? m.key.substr(0, 64) + "..." : m.key,
                         "is not a scene field" + did_you_mean(m.key, keys));
            continue;
        }
        parser.field(*field, m.value, s);
    }
    // Settings that exclude each other, reported at the later of the two.
    const std::pair<const char*, const char*> exclusive[] = {
        {"texture", "graph"}, {"bump", "displace"}, {"env_cube", "env_sphere"}};
    for (const auto& [a, b] : exclusive) {
        const auto* ma = doc->find(a);
        const auto* mb = doc->find(b);
        if (!ma || !mb) continue;
        const bool b_later = mb->key_loc.line > ma->key_loc.line || (mb->key_loc.line == ma->key_loc.line &&
                                                                     mb->key_loc.column > ma->key_loc.column);
        const auto* later = b_later ? mb : ma;
        parser.error(later->key_loc, later->key,
                     std::string("cannot be given with '") + (b_later ? a : b) + "': they are exclusive");
    }
    if (diags.has_errors()) return std::nullopt;
    return s;
}

std::optional<PreviewSettings> load_scene(const std::string& path, Diagnostics& diags) {
    using Kind = FileReadFailure::Kind;
    FileReadFailure failure;
    const std::optional<std::string> text = read_file(path, kMaxSceneFileBytes, failure);
    if (!text) {
        diags.error({}, failure.kind == Kind::Missing      ? "cannot open the scene file: no such file"
                        : failure.kind == Kind::NotRegular ? "not a regular file"
                        : failure.kind == Kind::SizeUnknown || failure.kind == Kind::TooLarge
                            ? "scene files are at most 1 MiB"
                            : "cannot read the scene file");
        return std::nullopt;
    }
    return parse_scene(*text, path, diags);
}

}  // namespace texgraph
