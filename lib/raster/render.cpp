#include "raster/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "graph/eval.hpp"
#include "noise/simd.hpp"
#include "parallel/parallel.hpp"
#include "raster/raster.hpp"

namespace texgraph {

using parallel::parallel_chunks;

namespace {

constexpr int kTile = 64;

struct Fragment {
    glm::vec3 p, n;
    glm::vec4 tangent{0.0f};
    glm::vec2 uv, duv_dx, duv_dy;
    glm::vec3 solid{1.0f};
    uint32_t source = 0;  // the mesh triangle
};

glm::vec3 normalize_or(glm::vec3 v, glm::vec3 fallback) {
    const float len = glm::length(v);
    return len > 0.0f && std::isfinite(len) ? v / len : fallback;
}

}  // namespace

Image render(const Scene& scene, const Camera& camera, const RenderOptions& o, RenderScratch* scratch) {
    Image out;
    render(scene, camera, o, out, scratch);
    return out;
}

void render(const Scene& scene, const Camera& camera, const RenderOptions& o, Image& out,
            RenderScratch* scratch) {
    if (o.width < 1 || o.height < 1 || o.width > kMaxRasterSide || o.height > kMaxRasterSide)
        throw std::invalid_argument("render: size must be in [1, " + std::to_string(kMaxRasterSide) +
                                    "] per side");
    const Mesh& mesh = *scene.mesh;
    const int W = o.width, H = o.height;
    // The view's half extents at distance 1: tan(fov / 2) vertically, times the aspect ratio
    // horizontally.
    const double aspect = static_cast<double>(W) / H;
    const double tan_half = std::tan(camera.fov_deg * 3.14159265358979323846 / 360.0);
    const glm::dmat4 world_to_clip = camera_matrix(camera, aspect);

    RenderScratch own;
    RenderScratch& scr = scratch ? *scratch : own;

    // Vertex stage.
    std::vector<glm::vec4>& clip = scr.clip;
    transform_vertices(mesh.positions, world_to_clip, clip, o.threads);
    // Back faces of closed parts are culled when the eye is outside the sphere that holds
    // them by more than the near plane's reach from the eye (so the plane cuts none).
    const int8_t* cull = nullptr;
    if (scene.closed && scene.closed->radius >= 0.0f && scene.closed->side.size() == mesh.triangle_count()) {
        const double near_reach =
            camera.near_plane * std::sqrt(1.0 + tan_half * tan_half * (1.0 + aspect * aspect));
        const double eye_distance =
            glm::length(glm::dvec3(camera.position) - glm::dvec3(scene.closed->centre));
        if (eye_distance > (static_cast<double>(scene.closed->radius) + near_reach) * (1.0 + 1e-6))
            cull = scene.closed->side.data();
    }
    setup_triangles(clip, mesh.indices, W, H, scr.triangles, scr.parts, o.threads, cull);
    // The shadow lookup compares against the plane the depth pass drew: each triangle's
    // geometric normal (its first vertex's normal where it has no area).
    std::vector<glm::vec3>& face_normals = scr.face_normals;
    if (scene.shadows) {
        face_normals.resize(mesh.triangle_count());
        parallel_chunks(face_normals.size(), 16384, o.threads, [&](size_t first, size_t last) {
            for (size_t t = first; t < last; ++t) {
                const uint32_t* v = &mesh.indices[3 * t];
                face_normals[t] = normalize_or(glm::cross(mesh.positions[v[1]] - mesh.positions[v[0]],
                                                          mesh.positions[v[2]] - mesh.positions[v[0]]),
                                               mesh.normals[v[0]]);
            }
        });
    }
    const std::vector<RasterTriangle>& tris = scr.triangles;
    rasterize(tris, W, H, scr.raster, o.threads);
    const RasterBuffer& buf = scr.raster;

    // Camera frame for the background rays: pixel centre -> world direction.
    const glm::dvec3 eye(camera.position);
    const glm::dmat4 view = view_matrix(eye, glm::dvec3(camera.target));
    const glm::mat3 eye_to_world = glm::mat3(glm::transpose(glm::dmat3(view)));
    const glm::vec3 to_light = normalize_or(-o.light_dir, glm::vec3(0, 1, 0));
    const bool solid = scene.solid.program && scene.solid.output;
    const bool has_environment = scene.environment && scene.environment->kind != EnvironmentMap::Kind::None;
    // The tangent frame is only built for a normal or bump map (on the mesh, not the ground).
    const bool needs_tangent = scene.normal_map || (scene.height_map && o.bump != 0.0f);

    // Every pixel is written below, by the thread that shades its tile.
    if (out.width() != W || out.height() != H || out.channels() != 4) out = Image::uninitialized(W, H, 4);
    const int tiles_x = (W + kTile - 1) / kTile, tiles_y = (H + kTile - 1) / kTile;
    parallel_chunks(static_cast<size_t>(tiles_x) * tiles_y, 1, o.threads, [&](size_t first, size_t last) {
        std::vector<Fragment> frags;
        std::vector<int> pixel_of;  // fragment -> pixel index in the tile
        std::unique_ptr<EvalContext> ctx;
        if (solid) ctx = std::make_unique<EvalContext>(*scene.solid.program);
        std::vector<float> bx, by, bz;
        // The uv derivatives of each 2 x 2 quad of the tile for the last triangle seen in it:
        // they depend on the quad and the triangle only, so the quad's other pixels on the
        // same triangle reuse them (the same bits as computing them again).
        struct QuadDerivatives {
            uint32_t id = kNoTriangle;
            glm::vec2 dx, dy;
        };
        std::vector<QuadDerivatives> quads(static_cast<size_t>(kTile / 2) * (kTile / 2));
        // The interpolation planes of the triangles met last (a pixel's neighbours mostly
        // show the same few), by triangle index.
        struct CachedPlanes {
            uint32_t id = kNoTriangle;
            SourcePlanes planes;
        };
        std::array<CachedPlanes, 8> plane_cache;
        for (size_t tile = first; tile < last; ++tile) {
            const int x0 = static_cast<int>(tile % tiles_x) * kTile,
                      y0 = static_cast<int>(tile / tiles_x) * kTile;
            const int x1 = std::min(x0 + kTile, W), y1 = std::min(y0 + kTile, H);
            frags.clear();
            pixel_of.clear();
            for (auto& q : quads) q.id = kNoTriangle;
            // Attributes of every covered pixel.
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const uint32_t id = buf.triangle[static_cast<size_t>(y) * W + x];
                    if (id == kNoTriangle) continue;
                    const RasterTriangle& t = tris[id];
                    const uint32_t* v = &mesh.indices[3 * static_cast<size_t>(t.source)];
                    CachedPlanes& cached = plane_cache[id & (plane_cache.size() - 1)];
                    if (cached.id != id) cached = {id, SourcePlanes(t, o.perspective_correct)};
                    const SourcePlanes& planes = cached.planes;
                    auto uv_at = [&](double px, double py) {
                        const glm::vec3 b = planes.at(px, py);
                        return b.x * mesh.uvs[v[0]] + b.y * mesh.uvs[v[1]] + b.z * mesh.uvs[v[2]];
                    };
                    const glm::vec3 b = planes.at(x + 0.5, y + 0.5);
                    Fragment f;
                    f.p =
                        b.x * mesh.positions[v[0]] + b.y * mesh.positions[v[1]] + b.z * mesh.positions[v[2]];
                    f.n = b.x * mesh.normals[v[0]] + b.y * mesh.normals[v[1]] + b.z * mesh.normals[v[2]];
                    if (needs_tangent)
                        f.tangent =
                            b.x * mesh.tangents[v[0]] + b.y * mesh.tangents[v[1]] + b.z * mesh.tangents[v[2]];
                    f.uv = b.x * mesh.uvs[v[0]] + b.y * mesh.uvs[v[1]] + b.z * mesh.uvs[v[2]];
                    QuadDerivatives& quad =
                        quads[static_cast<size_t>((y - y0) >> 1) * (kTile / 2) + ((x - x0) >> 1)];
                    if (quad.id != id) {
                        const double qx = (x & ~1) + 0.5, qy = (y & ~1) + 0.5;
                        const glm::vec2 q00 = uv_at(qx, qy);
                        quad = {id, uv_at(qx + 1.0, qy) - q00, uv_at(qx, qy + 1.0) - q00};
                    }
                    f.duv_dx = quad.dx;
                    f.duv_dy = quad.dy;
                    f.source = t.source;
                    frags.push_back(f);
                    pixel_of.push_back((y - y0) * kTile + (x - x0));
                }
            // The solid texture, in blocks of the tile's fragments (padded to the SIMD
            // granule by repeating the last point, as the bake does).
            if (solid && !frags.empty()) {
                for (size_t s = 0; s < frags.size(); s += kMaxBlock) {
                    const size_t n = std::min(kMaxBlock, frags.size() - s);
                    const size_t padded = noise::pad_to_granule(n);
                    bx.resize(padded);
                    by.resize(padded);
                    bz.resize(padded);
                    for (size_t i = 0; i < padded; ++i) {
                        const glm::vec3& p = frags[s + std::min(i, n - 1)].p;
                        bx[i] = p.x, by[i] = p.y, bz[i] = p.z;
                    }
                    const Block blk = ctx->block(bx.data(), by.data(), bz.data(), padded);
                    const Value val = ctx->input(scene.solid.output->source, blk);
                    for (size_t i = 0; i < n; ++i)
                        frags[s + i].solid = glm::vec3(val.plane(0)[i], val.plane(1)[i], val.plane(2)[i]);
                }
            }
            // Shading.
            size_t next = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    float* px = out.pixel(x, y);
                    const int local = (y - y0) * kTile + (x - x0);
                    const bool covered = next < frags.size() && pixel_of[next] == local;
                    if (!covered && !has_environment) {  // transparent black
                        px[0] = px[1] = px[2] = px[3] = 0.0f;
                        continue;
                    }
                    const glm::vec3 ray_eye(
                        static_cast<float>(((x + 0.5) / W * 2.0 - 1.0) * tan_half * aspect),
                        static_cast<float>((1.0 - (y + 0.5) / H * 2.0) * tan_half), -1.0f);
                    const glm::vec3 ray = glm::normalize(eye_to_world * ray_eye);
                    if (!covered) {  // the environment as the background
                        const glm::vec3 c = scene.environment->lookup(ray);
                        px[0] = c.r, px[1] = c.g, px[2] = c.b, px[3] = 1.0f;
                        continue;
                    }
                    const Fragment& f = frags[next++];
                    const glm::vec3 view_dir = -ray;
                    glm::vec3 n = normalize_or(f.n, glm::vec3(0, 1, 0));
                    const bool ground = f.source >= scene.ground_first_triangle;
                    const bool back = glm::dot(n, view_dir) < 0.0f;
                    if (back) n = -n;
                    if (!ground && needs_tangent) {
                        // Tangent frame (t, b, n); b is image-up v, the normal map's +Y.
                        glm::vec3 t = glm::vec3(f.tangent);
                        t = normalize_or(t - n * glm::dot(n, t), glm::vec3(1, 0, 0));
                        const float sign = f.tangent.w < 0.0f ? -1.0f : 1.0f;
                        const glm::vec3 bt = glm::cross(n, t) * (back ? -sign : sign);
                        glm::vec3 ts;
                        if (scene.normal_map) {
                            const glm::vec4 s = scene.normal_map->sample(f.uv, f.duv_dx, f.duv_dy, o.filter,
                                                                         o.max_anisotropy);
                            ts = glm::vec3(s) * 2.0f - 1.0f;
                        } else {
                            // Central differences of the height over one texel of level 0;
                            // image v runs down, so the slope along image-up v is -dh/dv.
                            const Texture& hm = *scene.height_map;
                            const float du = 1.0f / hm.width(), dv = 1.0f / hm.height();
                            const float dhdu = (hm.bilinear(0, f.uv + glm::vec2(du, 0)).r -
                                                hm.bilinear(0, f.uv - glm::vec2(du, 0)).r) /
                                               (2 * du);
                            const float dhdv = (hm.bilinear(0, f.uv + glm::vec2(0, dv)).r -
                                                hm.bilinear(0, f.uv - glm::vec2(0, dv)).r) /
                                               (2 * dv);
                            ts = glm::normalize(glm::vec3(-o.bump * dhdu, o.bump * dhdv, 1.0f));
                        }
                        n = normalize_or(t * ts.x + bt * ts.y + n * ts.z, n);
                    }
                    glm::vec3 base(1.0f);
                    if (ground)
                        base = glm::vec3(kGroundAlbedo);
                    else if (solid)
                        base = f.solid;
                    else if (scene.texture)
                        base = glm::vec3(
                            scene.texture->sample(f.uv, f.duv_dx, f.duv_dy, o.filter, o.max_anisotropy));
                    glm::vec3 c = base;
                    if (o.texture_mode == TextureMode::Modulate && o.shading == Shading::Phong) {
                        const Material& m = o.material;
                        const float ndl = std::max(0.0f, glm::dot(n, to_light));
                        // Where n.l is 0 the light's terms are 0 whatever the shadow: no lookup.
                        const float lit = scene.shadows && ndl > 0.0f
                                              ? scene.shadows->lit(f.p, face_normals[f.source])
                                              : 1.0f;
                        const glm::vec3 h = normalize_or(to_light + view_dir, n);
                        const float spec =
                            ndl > 0.0f ? std::pow(std::max(0.0f, glm::dot(n, h)), m.shininess) : 0.0f;
                        c = m.ka * base + lit * (m.kd * ndl * base + glm::vec3(m.ks * spec));
                    }
                    if (o.shading == Shading::Pbr) {
                        PbrSurface surf;
                        surf.base_color = base;
                        surf.roughness = o.roughness;
                        surf.metallic = o.metallic;
                        float ao = 1.0f;
                        glm::vec3 emissive(0.0f);
                        if (ground) {
                            surf.roughness = 1.0f;
                            surf.metallic = 0.0f;
                        } else {
                            auto sample = [&](const Texture* t) {
                                return t->sample(f.uv, f.duv_dx, f.duv_dy, o.filter, o.max_anisotropy);
                            };
                            if (scene.roughness_map) surf.roughness = sample(scene.roughness_map).r;
                            if (scene.metallic_map)
                                surf.metallic = std::clamp(sample(scene.metallic_map).r, 0.0f, 1.0f);
                            if (scene.ao_map) ao = std::clamp(sample(scene.ao_map).r, 0.0f, 1.0f);
                            if (scene.emissive_map) emissive = glm::vec3(sample(scene.emissive_map));
                        }
                        c = emissive;
                        if (o.light_intensity != 0.0f) {
                            const glm::vec3 direct = pbr_direct(surf, n, view_dir, to_light);
                            if (direct != glm::vec3(0.0f)) {
                                const float lit =
                                    scene.shadows ? scene.shadows->lit(f.p, face_normals[f.source]) : 1.0f;
                                c += (kPbrPi * o.light_intensity * lit) * direct;
                            }
                        }
                        if (scene.ibl) c += pbr_ambient(surf, n, view_dir, *scene.ibl, ao);
                    }
                    if (has_environment && o.reflect > 0.0f) {
                        const glm::vec3 r = glm::reflect(ray, n);
                        c = glm::mix(c, scene.environment->lookup(r), o.reflect);
                    }
                    px[0] = c.r, px[1] = c.g, px[2] = c.b, px[3] = 1.0f;
                }
        }
    });
}

}  // namespace texgraph
