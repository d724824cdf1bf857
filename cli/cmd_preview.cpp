// texgraph preview --mesh sphere --texture IMG --size WxH -o preview.png: a texture on a mesh,
// drawn by texgraph's software rasterizer (lib/raster).

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "bake/bake.hpp"
#include "bake/material.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "image/image_io.hpp"
#include "mesh/mesh.hpp"
#include "raster/raster.hpp"
#include "raster/render.hpp"
#include "raster/scene_file.hpp"

namespace texgraph::cli {

namespace {

// Largest texture side and frame side the preview accepts, and the triangle budget of
// displacement's subdivision.
constexpr int kMaxTextureSide = 16384;
// Texels of one texture (its RGBA float pyramid is 21 bytes a texel: about 1.4 GiB) and
// pixels of one frame (about 24 bytes a pixel with the raster buffers).
constexpr double kMaxTexels = double(size_t{1} << 26);
constexpr double kMaxFramePixels = kMaxPreviewPixels;
constexpr size_t kDisplaceTriangles = size_t{1} << 21;

// The material roles --shading pbr reads from a graph, in the order they are baked.
constexpr std::array<const char*, 6> kPbrRoles = {"albedo",   "normal", "roughness",
                                                  "metallic", "ao",     "emissive"};

bool parse_vec3(const std::string& flag, const std::string& text, glm::vec3& out) {
    std::array<float, 3> v{};
    std::stringstream ss(text);
    std::string part;
    int k = 0;
    bool ok = true;
    while (ok && std::getline(ss, part, ',')) {
        if (k >= 3) {
            ok = false;
            break;
        }
        size_t used = 0;
        try {
            const double d = std::stod(part, &used);
            if (used != part.size() || !std::isfinite(d) || std::abs(d) > 1e18) ok = false;
            v[static_cast<size_t>(k++)] = static_cast<float>(d);
        } catch (const std::exception&) {
            ok = false;
        }
    }
    if (!ok || k != 3 || (!text.empty() && text.back() == ',')) {
        print_error(flag + ": expected three finite numbers x,y,z, got '" + text + "'");
        return false;
    }
    out = {v[0], v[1], v[2]};
    return true;
}

bool parse_size(const std::string& text, int& w, int& h) {
    const auto x = text.find('x');
    auto number = [](const std::string& s, int& out) {
        if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return false;
        out = std::stoi(s);
        return out >= 1 && out <= kMaxRasterSide;
    };
    if (x == std::string::npos || !number(text.substr(0, x), w) || !number(text.substr(x + 1), h)) {
        print_error("--size: expected WxH with each side in [1, " + std::to_string(kMaxRasterSide) +
                    "], got '" + text + "'");
        return false;
    }
    if (double(w) * h > kMaxFramePixels) {
        print_error("--size: " + text + " is more than the 64 M pixels a frame may have");
        return false;
    }
    return true;
}

// Reads an image for a texture, bounded in size. `colour` images tagged sRGB are decoded to
// linear; data images (normal and height maps) are read as stored.
std::optional<Image> read_texture(const std::string& flag, const std::string& path, bool colour) {
    std::string error;
    const auto info = read_image_info(path, error);
    if (!info) {
        print_error(flag + ": " + error);
        return std::nullopt;
    }
    if (info->width > kMaxTextureSide || info->height > kMaxTextureSide ||
        double(info->width) * info->height > kMaxTexels) {
        print_error(flag + ": " + path + " is " + std::to_string(info->width) + "x" +
                    std::to_string(info->height) + "; textures are at most " +
                    std::to_string(kMaxTextureSide) + " per side and 64 M texels");
        return std::nullopt;
    }
    if (info->channels < 1 || info->channels > 4) {
        print_error(flag + ": " + path + " has " + std::to_string(info->channels) +
                    " channels; textures have 1 to 4");
        return std::nullopt;
    }
    auto img = read_image(path, error, colour && info->srgb);
    if (!img) print_error(flag + ": " + error);
    return img;
}

// Frame k of a turntable: "name.003.png" beside "name.png".
std::string frame_path(const std::string& output, int k) {
    const auto dot = output.find_last_of('.');
    char index[16];
    std::snprintf(index, sizeof index, ".%03d", k);
    return output.substr(0, dot) + index + output.substr(dot);
}

// Bytes of a texture made from a W x H file of `channels` channels: the float image read
// and its RGBA float pyramid (4/3 of 16 bytes a texel).
double texture_bytes(double w, double h, double channels) { return w * h * (4.0 * channels + 64.0 / 3.0); }

// The memory a preview plans to use, from the sizes known before any texture is read: the
// mesh as drawn (after --displace's subdivision: 60 bytes a vertex with the welding map;
// a triangle's indices, its raster setup twice (the per-chunk lists and the frame's list),
// its bounding box, a bin entry and its closed-part side), each texture (headers read here), the frame's
// buffers (24 bytes a pixel), the contact sheet and the shadow map. nullopt after printing
// an error for a texture whose header cannot be read.
std::optional<double> preview_bytes(const PreviewSettings& a, const RenderOptions& ro, const Mesh& mesh,
                                    const std::vector<std::pair<std::string, std::string>>& images,
                                    int graph_maps) {
    double triangles = static_cast<double>(mesh.triangle_count());
    double vertices = static_cast<double>(mesh.vertex_count());
    if (a.displace) {
        // As the subdivision loop in run_preview: each level makes 4 triangles of one and at
        // most 3 vertices per old triangle (fewer where edges are shared).
        for (int level = 0;
             level < 8 && triangles * 4 <= double(kDisplaceTriangles) && triangles < double(size_t{1} << 19);
             ++level) {
            vertices += 3 * triangles;
            triangles *= 4;
        }
    }
    constexpr double kTriangleBytes = 3 * sizeof(uint32_t) + 2 * sizeof(RasterTriangle) +
                                      sizeof(RasterBuffer::Range) + sizeof(uint32_t) + 1;
    double bytes = vertices * 60.0 + triangles * kTriangleBytes;
    for (const auto& [flag, path] : images) {
        std::string error;
        const auto info = read_image_info(path, error);
        if (!info) {
            print_error(flag + ": " + error);
            return std::nullopt;
        }
        bytes += texture_bytes(info->width, info->height, info->channels);
    }
    bytes += graph_maps * texture_bytes(a.texture_size, a.texture_size, 4);
    const double pixels = double(ro.width) * ro.height;
    bytes += pixels * 24.0;
    if (a.turntable > 0) bytes += pixels * a.turntable * 16.0;
    if (a.shadows) bytes += double(a.shadow_res) * a.shadow_res * 28.0;
    return bytes;
}

int run_preview(const PreviewSettings& a, bool quiet, const std::string& max_memory) {
    // Flags first: every bad value is a usage error before any work.
    for (const auto& [flag, value] : {std::pair<const char*, const std::string*>{"--mesh", &a.mesh},
                                      {"--size", &a.size},
                                      {"-o", &a.output}})
        if (value->empty()) {
            print_error(std::string(flag) + " is required (on the command line or in the --scene file)");
            return kExitBadInput;
        }
    std::optional<WrapMode> wrap;
    if (!parse_wrap_flag(a.wrap, wrap)) return kExitBadInput;
    const auto filter = parse_texture_filter(a.filter);
    if (!filter) {
        print_error("--filter: expected nearest, bilinear or trilinear, got '" + a.filter + "'");
        return kExitBadInput;
    }
    RenderOptions ro;
    ro.filter = *filter;
    ro.max_anisotropy = a.anisotropy;
    ro.threads = a.threads;
    ro.perspective_correct = !a.no_perspective_correct;
    if (a.shading == "unlit") {
        ro.shading = Shading::Unlit;
    } else if (a.shading == "pbr") {
        ro.shading = Shading::Pbr;
    } else if (a.shading != "phong" && a.shading != "auto") {
        print_error("--shading: expected auto, unlit, phong or pbr, got '" + a.shading + "'");
        return kExitBadInput;
    }
    if (!a.graph_output.empty() && a.graph.empty()) {
        print_error("--output needs --graph G.json (it names one of the graph's outputs)");
        return kExitBadInput;
    }
    if (!a.graph_output.empty() && ro.shading == Shading::Pbr) {
        print_error("--output shows one output (unlit or phong); --shading pbr shows the whole material");
        return kExitBadInput;
    }
    // The flags' ranges are checked by CLI11 and the scene file's by its parser; these
    // catch a caller that fills the settings otherwise.
    struct Bounded {
        const char* flag;
        double value, max;
    };
    for (const Bounded& b : {Bounded{"--roughness", a.roughness, 1.0}, Bounded{"--metallic", a.metallic, 1.0},
                             Bounded{"--light-intensity", a.light_intensity, 1e6}})
        if (!(b.value >= 0.0 && b.value <= b.max)) {
            print_error(std::string(b.flag) + ": expected a number in [0, " + (b.max == 1.0 ? "1" : "1e6") +
                        "], got " + std::to_string(b.value));
            return kExitBadInput;
        }
    ro.roughness = static_cast<float>(a.roughness);
    ro.metallic = static_cast<float>(a.metallic);
    ro.light_intensity = static_cast<float>(a.light_intensity);
    if (a.texture_mode == "replace") {
        ro.texture_mode = TextureMode::Replace;
    } else if (a.texture_mode != "modulate") {
        print_error("--texture-mode: expected replace or modulate, got '" + a.texture_mode + "'");
        return kExitBadInput;
    }
    if (!parse_size(a.size, ro.width, ro.height)) return kExitBadInput;
    Camera camera;
    camera.fov_deg = static_cast<float>(a.fov);
    bool have_pos = false, have_target = false;
    if (!a.camera_pos.empty()) {
        if (!parse_vec3("--camera-pos", a.camera_pos, camera.position)) return kExitBadInput;
        have_pos = true;
    }
    if (!a.camera_target.empty()) {
        if (!parse_vec3("--camera-target", a.camera_target, camera.target)) return kExitBadInput;
        have_target = true;
    }
    if (!a.light_dir.empty()) {
        if (!parse_vec3("--light-dir", a.light_dir, ro.light_dir)) return kExitBadInput;
        if (glm::length(ro.light_dir) == 0.0f) {
            print_error("--light-dir: the direction must not be zero");
            return kExitBadInput;
        }
    }
    if (have_pos && have_target && camera.position == camera.target) {
        print_error("--camera-pos and --camera-target must differ");
        return kExitBadInput;
    }
    if (!a.texture.empty() && !a.graph.empty()) {
        print_error("--texture and --graph are exclusive");
        return kExitBadInput;
    }
    if (a.solid && a.graph.empty()) {
        print_error("--solid needs --graph G.json");
        return kExitBadInput;
    }
    if (!a.env_cube.empty() && !a.env_sphere.empty()) {
        print_error("--env-cube and --env-sphere are exclusive");
        return kExitBadInput;
    }
    if (a.bump && a.displace) {
        print_error("--bump and --displace are exclusive");
        return kExitBadInput;
    }
    if ((a.bump || a.displace) && a.height_map.empty() && a.graph.empty()) {
        print_error(std::string(a.bump ? "--bump" : "--displace") +
                    " needs --height-map IMG (or a --graph with a height output)");
        return kExitBadInput;
    }
    if (!a.height_map.empty() && !a.bump && !a.displace) {
        print_error("--height-map needs --bump S or --displace S");
        return kExitBadInput;
    }
    for (const auto& [flag, v] :
         {std::pair<const char*, std::optional<double>>{"--bump", a.bump}, {"--displace", a.displace}})
        if (v && (!std::isfinite(*v) || std::abs(*v) > 1e6)) {
            print_error(std::string(flag) + ": expected a finite number, got " + std::to_string(*v));
            return kExitBadInput;
        }
    const auto format = format_for_path(a.output);
    if (!format) {
        print_error(a.output + ": unsupported output format (use .png or .exr, or .tif, .jpg, ...)");
        return kExitBadInput;
    }
    if (a.turntable > 0 &&
        static_cast<double>(a.turntable) * ro.width * ro.height > static_cast<double>(size_t{1} << 26)) {
        print_error("--turntable: " + std::to_string(a.turntable) + " frames of " + a.size +
                    " make a contact sheet of more than 64 M pixels");
        return kExitBadInput;
    }
    if (!a.env_cube.empty() && a.env_cube.find("{face}") == std::string::npos) {
        print_error("--env-cube: the pattern must contain {face} (replaced by px nx py ny pz nz), got '" +
                    a.env_cube + "'");
        return kExitBadInput;
    }
    const auto limit = parse_max_memory(max_memory);
    if (!limit) return kExitBadInput;
    // Every file this run reads, by flag; the output and the turntable's frames must be none
    // of them.
    std::vector<std::pair<std::string, std::string>> images;
    for (const auto& [flag, path] : {std::pair<const char*, const std::string&>{"--texture", a.texture},
                                     {"--normal-map", a.normal_map},
                                     {"--height-map", a.height_map},
                                     {"--env-sphere", a.env_sphere}})
        if (!path.empty()) images.emplace_back(flag, path);
    if (!a.env_cube.empty())
        for (int f = 0; f < 6; ++f)
            images.emplace_back("--env-cube",
                                replace_all(a.env_cube, "{face}", cube_face_name(static_cast<CubeFace>(f))));
    std::vector<std::pair<std::string, std::string>> inputs = images;
    inputs.emplace_back("--mesh", a.mesh);
    if (!a.graph.empty()) inputs.emplace_back("--graph", a.graph);
    std::vector<std::string> outputs = {a.output};
    for (int k = 0; k < a.turntable; ++k) outputs.push_back(frame_path(a.output, k));
    for (const auto& out : outputs)
        for (const auto& [flag, path] : inputs)
            if (same_path(out, path)) {
                print_error(out + ": refusing to overwrite the " + flag + " file");
                return kExitBadInput;
            }
    ro.reflect = static_cast<float>(a.reflect);
    ro.material = {static_cast<float>(a.ka), static_cast<float>(a.kd), static_cast<float>(a.ks),
                   static_cast<float>(a.shininess)};
    if (a.bump) ro.bump = static_cast<float>(*a.bump);
    if (a.subdivide_scheme != "loop" && a.subdivide_scheme != "midpoint") {
        print_error("--subdivide-scheme: expected loop or midpoint, got '" + a.subdivide_scheme + "'");
        return kExitBadInput;
    }
    const bool loop = a.subdivide_scheme == "loop";

    const auto t0 = std::chrono::steady_clock::now();
    // The mesh.
    Mesh mesh;
    try {
        const bool primitive =
            a.mesh == "sphere" || a.mesh == "cube" || a.mesh == "plane" || a.mesh == "torus";
        mesh = primitive ? make_primitive(a.mesh) : load_obj(a.mesh);
        validate_mesh(mesh, a.mesh);
    } catch (const MeshError& e) {
        print_error(std::string("--mesh: ") + e.what());
        return kExitBadInput;
    }
    try {
        for (int level = 0; level < a.subdivide; ++level)
            mesh = loop ? subdivide_loop(mesh) : subdivide_midpoint(mesh);
    } catch (const MeshError& e) {
        print_error(std::string("--subdivide: ") + e.what());
        return kExitBadInput;
    }

    // The graph, and which of its outputs the frame shows: --output's, the material's by
    // role (pbr), or the first.
    std::unique_ptr<Program> program;
    std::vector<const ProgramOutput*> shown;  // pbr: by kPbrRoles (null where missing)
    const ProgramOutput* graph_height = nullptr;
    if (!a.graph.empty()) {
        program = load_graph(a.graph);
        if (!program) return kExitBadInput;
        for (const auto& out : outputs)
            if (!check_not_an_input(out, a.graph, *program)) return kExitBadInput;
        if (program->outputs().empty()) {
            print_error(a.graph + ": the graph has no outputs");
            return kExitBadInput;
        }
        const ProgramOutput* picked = nullptr;
        if (!a.graph_output.empty()) {
            picked = program->output(a.graph_output);
            if (!picked) {
                std::vector<std::string> names;
                for (const auto& o : program->outputs()) names.push_back(o.name);
                std::string list;
                for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
                print_error("--output: the graph has no output '" + a.graph_output + "' (it has " + list +
                            ")" + did_you_mean(a.graph_output, names));
                return kExitBadInput;
            }
        }
        const bool material =
            find_material_output(*program, "roughness") || find_material_output(*program, "metallic");
        if (a.shading == "auto")
            ro.shading = picked ? Shading::Unlit : material ? Shading::Pbr : Shading::Phong;
        if (ro.shading == Shading::Pbr) {
            for (const char* role : kPbrRoles) shown.push_back(find_material_output(*program, role));
            if (a.solid) std::fill(shown.begin() + 1, shown.end(), nullptr);  // only the colour is live
        } else {
            shown.push_back(picked ? picked : &program->outputs()[0]);
        }
        if (a.height_map.empty() && (a.bump || a.displace)) {
            graph_height = find_material_output(*program, "height");
            if (!graph_height) {
                print_error(std::string(a.bump ? "--bump" : "--displace") +
                            " needs --height-map IMG or a height output in " + a.graph);
                return kExitBadInput;
            }
        }
    } else if (a.shading == "auto") {
        ro.shading = Shading::Phong;
    }
    int graph_maps = graph_height ? 1 : 0;
    for (const ProgramOutput* o : shown) graph_maps += o && !(a.solid && o == shown[0]);
    const auto planned = preview_bytes(a, ro, mesh, images, graph_maps);
    if (!planned) return kExitBadInput;
    if (*planned > static_cast<double>(*limit)) {
        print_error("the preview needs about " + std::to_string(static_cast<size_t>(*planned) >> 20) +
                    " MiB (mesh, textures, frame), " + memory_limit_text(*limit));
        return kExitBadInput;
    }

    // Textures.
    Texture texture, normal_map, height_map, roughness_map, metallic_map, ao_map, emissive_map;
    Scene scene;
    scene.mesh = &mesh;
    if (!a.texture.empty()) {
        const auto img = read_texture("--texture", a.texture, true);
        if (!img) return kExitBadInput;
        texture = Texture(*img, *wrap, a.threads);
        scene.texture = &texture;
    }
    if (program) {
        if (a.solid && shown[0]) scene.solid = {program.get(), shown[0]};
        BakeOptions bo;
        bo.width = bo.height = a.texture_size;
        bo.threads = a.threads;
        for (const ProgramOutput* o : shown)
            if (o && !(a.solid && o == shown[0])) bo.outputs.push_back(o->name);
        if (graph_height) bo.outputs.push_back(graph_height->name);
        if (!bo.outputs.empty()) {
            auto baked = bake_2d(*program, bo);
            for (auto& b : baked) {
                Texture* dst = nullptr;
                const Texture** slot = nullptr;
                if (b.output == graph_height) {
                    height_map = Texture(b.image, *wrap, a.threads);
                    if (a.bump) scene.height_map = &height_map;
                }
                if (b.output == shown[0]) dst = &texture, slot = &scene.texture;
                for (size_t r = 1; r < shown.size(); ++r) {
                    if (b.output != shown[r]) continue;
                    Texture* maps[] = {&normal_map, &roughness_map, &metallic_map, &ao_map, &emissive_map};
                    const Texture** slots[] = {&scene.normal_map, &scene.roughness_map, &scene.metallic_map,
                                               &scene.ao_map, &scene.emissive_map};
                    dst = maps[r - 1], slot = slots[r - 1];
                }
                if (!dst) continue;
                // The renderer reads OpenGL (+Y) normal maps.
                if (b.output->normal_map && b.output->normal_convention == NormalConvention::DirectX &&
                    b.image.channels() >= 2)
                    for (int y = 0; y < b.image.height(); ++y)
                        for (int x = 0; x < b.image.width(); ++x)
                            b.image.pixel(x, y)[1] = 1.0f - b.image.pixel(x, y)[1];
                if (slot == &scene.normal_map && !a.normal_map.empty()) continue;  // the flag's map wins
                *dst = Texture(b.image, *wrap, a.threads);
                *slot = dst;
            }
        }
    }
    if (!a.normal_map.empty()) {
        const auto img = read_texture("--normal-map", a.normal_map, false);
        if (!img) return kExitBadInput;
        normal_map = Texture(*img, *wrap, a.threads);
        scene.normal_map = &normal_map;
    }
    if (!a.height_map.empty()) {
        const auto img = read_texture("--height-map", a.height_map, false);
        if (!img) return kExitBadInput;
        height_map = Texture(*img, *wrap, a.threads);
        if (a.bump) scene.height_map = &height_map;
    }
    if (a.displace) {
        // Subdivide until the triangles are small enough to carry the height map's
        // detail (or the budget is reached), then move the vertices along their normals.
        try {
            for (int level = 0; level < 8 && mesh.triangle_count() * 4 <= kDisplaceTriangles &&
                                mesh.triangle_count() < size_t{1} << 19;
                 ++level)
                mesh = loop ? subdivide_loop(mesh) : subdivide_midpoint(mesh);
        } catch (const MeshError& e) {
            print_error(std::string("--displace: ") + e.what());
            return kExitBadInput;
        }
        displace(mesh, static_cast<float>(*a.displace),
                 [&](glm::vec2 uv) { return height_map.bilinear(0, uv).r; });
    }

    // Environment.
    EnvironmentMap env;
    if (!a.env_sphere.empty()) {
        const auto img = read_texture("--env-sphere", a.env_sphere, true);
        if (!img) return kExitBadInput;
        env.kind = EnvironmentMap::Kind::Sphere;
        env.sphere = Texture(*img, WrapMode::Clamp, a.threads);
    } else if (!a.env_cube.empty()) {
        env.kind = EnvironmentMap::Kind::Cube;
        for (int f = 0; f < 6; ++f) {
            const auto img = read_texture(
                "--env-cube", replace_all(a.env_cube, "{face}", cube_face_name(static_cast<CubeFace>(f))),
                true);
            if (!img) return kExitBadInput;
            env.faces[static_cast<size_t>(f)] = Texture(*img, WrapMode::Clamp, a.threads);
        }
    }
    if (env.kind != EnvironmentMap::Kind::None) scene.environment = &env;

    // Camera framing from the mesh's bounds where the flags leave it open.
    glm::vec3 centre;
    float radius;
    mesh.bounds(centre, radius);
    radius = std::max(radius, 1e-6f);
    if (!have_target) camera.target = centre;
    if (!have_pos) {
        const float dist = radius / std::sin(glm::radians(camera.fov_deg) * 0.5f) * 1.05f;
        camera.position = camera.target + glm::normalize(glm::vec3(0.0f, 0.35f, 1.0f)) * dist;
    }
    if (a.ground) {
        // A square twice the mesh's bounding sphere wide, just under its lowest point (not
        // at it: a flat bottom face would tie with it in depth).
        float lowest = centre.y;
        for (const auto& p : mesh.positions) lowest = std::min(lowest, p.y);
        scene.ground_first_triangle = mesh.triangle_count();
        add_ground(mesh, glm::vec3(centre.x, lowest - 1e-3f * radius, centre.z), 2.0f * radius);
    }
    const float far_plane = glm::length(camera.position - centre) + (a.ground ? 3.0f : 2.0f) * radius;
    camera.far_plane = far_plane;
    camera.near_plane = far_plane * 1e-4f;
    if (env.kind == EnvironmentMap::Kind::Sphere)
        env.world_to_eye = glm::dmat3(view_matrix(glm::dvec3(camera.position), glm::dvec3(camera.target)));

    // Closed parts' back faces are hidden from an eye (or light) outside them: not drawn.
    const ClosedParts closed = find_closed_parts(mesh);
    scene.closed = &closed;

    // pbr's light from the environment, prefiltered once for every frame (a sphere map is
    // indexed in the first frame's eye space, as the reflections read it); without one, a
    // uniform sky of radiance ka.
    std::unique_ptr<ImageBasedLight> ibl;
    if (ro.shading == Shading::Pbr) {
        ibl = env.kind != EnvironmentMap::Kind::None
                  ? std::make_unique<ImageBasedLight>(env, a.threads)
                  : std::make_unique<ImageBasedLight>(glm::vec3(static_cast<float>(a.ka)));
        scene.ibl = ibl.get();
    }

    std::unique_ptr<ShadowMap> shadow_map;
    if (a.shadows) {
        ShadowOptions so;
        so.resolution = a.shadow_res;
        so.pcf = a.pcf;
        so.constant_bias = static_cast<float>(a.shadow_bias);
        so.slope_bias = static_cast<float>(a.shadow_slope_bias);
        so.threads = a.threads;
        so.closed = &closed;
        shadow_map = std::make_unique<ShadowMap>(mesh, ro.light_dir, so);
        scene.shadows = shadow_map.get();
    }

    WriteOptions wo;
    if (format->f32) {
        wo.depth = BitDepth::Float;  // EXR, HDR, TIFF: linear, exactly the computed values
    } else {
        wo.depth = format->default_depth(true);
        wo.srgb = true;
    }
    if (!create_parent_folder(a.output)) return kExitFailure;
    WriteTransaction files;
    std::string error;
    std::vector<std::string> summary;
    const std::string size_text = std::to_string(ro.width) + "x" + std::to_string(ro.height);
    if (a.turntable == 0) {
        const Image frame = render(scene, camera, ro);
        if (!files.write(frame, a.output, wo, error)) {
            print_error(error);
            return kExitFailure;
        }
        summary.push_back("wrote " + a.output + " (" + size_text + ", " +
                          std::to_string(mesh.triangle_count()) + " triangles)");
    } else {
        // N frames with the eye turned about the vertical axis through the target, and a
        // contact sheet of them all, written together or not at all.
        const int n = a.turntable;
        const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
        const int rows = (n + cols - 1) / cols;
        Image sheet(cols * ro.width, rows * ro.height, 4);
        const glm::vec3 offset = camera.position - camera.target;
        RenderScratch scratch;  // the frames share their buffers
        Image frame;            // and their framebuffer (each is written before the next)
        std::string first_name;
        for (int k = 0; k < n; ++k) {
            const float angle = 2.0f * 3.14159265f * static_cast<float>(k) / static_cast<float>(n);
            const float c = std::cos(angle), s = std::sin(angle);
            Camera cam = camera;
            cam.position = camera.target +
                           glm::vec3(c * offset.x + s * offset.z, offset.y, -s * offset.x + c * offset.z);
            render(scene, cam, ro, frame, &scratch);
            const std::string path = frame_path(a.output, k);
            if (k == 0) first_name = path;
            if (!files.write(frame, path, wo, error)) {
                print_error(error);
                return kExitFailure;
            }
            const int ox = (k % cols) * ro.width, oy = (k / cols) * ro.height;
            for (int y = 0; y < ro.height; ++y)
                std::copy_n(frame.pixel(0, y), static_cast<size_t>(ro.width) * 4, sheet.pixel(ox, y + oy));
        }
        if (!files.write(sheet, a.output, wo, error)) {
            print_error(error);
            return kExitFailure;
        }
        summary.push_back("wrote " + std::to_string(n) + " frames " + first_name + " ... (" + size_text +
                          ") and the contact sheet " + a.output);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return commit_and_report(files, summary, seconds, quiet, "rendered");
}

}  // namespace

Run add_preview_command(CLI::App& app) {
    auto args = std::make_shared<PreviewSettings>();
    auto scene = std::make_shared<std::string>();
    auto quiet = std::make_shared<bool>(false);
    auto max_memory = std::make_shared<std::string>();
    auto* cmd = app.add_subcommand("preview", "Draw a mesh with a texture (software rasterizer)");
    cmd->add_option("--scene", *scene,
                    "A scene JSON file with any of the settings below; flags given here override it");
    // One flag per setting, from the table the scene file is read with.
    using P = PreviewSettings;
    auto options = std::make_shared<std::vector<CLI::Option*>>();  // parallel to scene_fields()
    for (const auto& f : scene_fields()) {
        CLI::Option* opt = nullptr;
        switch (f.kind) {
            case SceneFieldKind::Flag:
                opt = cmd->add_flag(f.flag, (*args).*std::get<bool P::*>(f.member), f.help);
                break;
            case SceneFieldKind::Integer:
                opt = cmd->add_option(f.flag, (*args).*std::get<int P::*>(f.member), f.help)
                          ->check(CLI::Range(static_cast<int>(f.min), static_cast<int>(f.max)));
                break;
            case SceneFieldKind::Number:
                opt = cmd->add_option(f.flag, (*args).*std::get<double P::*>(f.member), f.help)
                          ->check(CLI::Range(f.min, f.max));
                break;
            case SceneFieldKind::OptionalNumber:  // bounded in run_preview, with its own message
                opt =
                    cmd->add_option(f.flag, (*args).*std::get<std::optional<double> P::*>(f.member), f.help);
                break;
            default:
                opt = cmd->add_option(f.flag, (*args).*std::get<std::string P::*>(f.member), f.help);
                break;
        }
        options->push_back(opt);
    }
    cmd->add_option(
        "--max-memory", *max_memory,
        "Refuse a preview whose estimated memory is above SIZE (default: half of physical memory)");
    cmd->add_flag("-q,--quiet", *quiet, "No summary");
    return [args, scene, quiet, max_memory, options] {
        if (scene->empty()) return run_preview(*args, *quiet, *max_memory);
        Diagnostics diags(*scene);
        auto settings = load_scene(*scene, diags);
        for (const auto& d : diags.items()) std::cerr << diags.format(d) << "\n";
        if (!settings) return kExitBadInput;
        const auto& fields = scene_fields();
        for (size_t i = 0; i < fields.size(); ++i)
            if ((*options)[i]->count() > 0) copy_setting(fields[i], *args, *settings);
        return run_preview(*settings, *quiet, *max_memory);
    };
}

}  // namespace texgraph::cli
