#include "raster/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "graph/eval.hpp"
#include "noise/simd.hpp"
#include "parallel/parallel.hpp"
#include "parallel/uninit.hpp"
#include "raster/fragment_simd.hpp"
#include "raster/raster.hpp"

namespace texgraph {

using parallel::parallel_chunks;

namespace {

constexpr int kTile = kRasterTile;

struct Fragment {
    glm::vec3 p, n;
    glm::vec4 tangent{0.0f};
    glm::vec2 uv, duv_dx, duv_dy;
    glm::vec3 solid{1.0f};
    uint32_t source = 0;  // the mesh triangle
};

// What the fragment stage of a tile works in, one per thread and kept from tile to tile and
// frame to frame (so nothing is allocated, or faulted in, per tile).
struct TileScratch {
    fragment::Fragments frags{static_cast<size_t>(kTile) * kTile};
    UninitVector<float> records;        // fragment::kRecordFloats per slot (make_record fills them)
    std::vector<uint32_t> slot_source;  // the mesh triangle of each slot
    std::vector<float> bx, by, bz;      // the solid texture's points
    // The records of the triangles met last in the tile, by a hash of the triangle index: a
    // row of the tile meets a few dozen, and the next row mostly the same.
    struct CachedSlot {
        uint32_t id = kNoTriangle;
        int32_t slot = 0;
    };
    static constexpr int kCacheBits = 9;
    std::vector<CachedSlot> slot_cache = std::vector<CachedSlot>(size_t{1} << kCacheBits);
    static size_t cache_index(uint32_t id) { return (id * 2654435761u) >> (32 - kCacheBits); }
};

// The thread's TileScratch while `in_use` holds it; a fresh one where the thread already
// holds its own (a task of the same frame stolen while the solid texture waits on its own
// parallel work).
class TileScratchLease {
public:
    TileScratchLease() {
        static thread_local TileScratch scratch;
        static thread_local bool busy = false;
        if (busy) {
            m_own = std::make_unique<TileScratch>();
            m_scratch = m_own.get();
        } else {
            busy = true;
            m_busy = &busy;
            m_scratch = &scratch;
        }
    }
    ~TileScratchLease() {
        if (m_busy) *m_busy = false;
    }
    TileScratchLease(const TileScratchLease&) = delete;
    TileScratchLease& operator=(const TileScratchLease&) = delete;
    TileScratch& get() { return *m_scratch; }

private:
    std::unique_ptr<TileScratch> m_own;
    TileScratch* m_scratch = nullptr;
    bool* m_busy = nullptr;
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
    setup_triangles(clip, mesh.indices, W, H, scr.triangles, scr.setup, o.threads, cull);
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

    // Scenes without per-fragment extras are shaded by the vector kernels (fragment_simd.hpp).
    const bool vector_shading = o.vector_shading && !needs_tangent && o.shading != Shading::Pbr &&
                                !scene.shadows && !(has_environment && o.reflect > 0.0f) &&
                                (o.max_anisotropy <= 1 || o.filter == TextureFilter::Nearest);
    // The per-fragment way needs positions for the shadow lookups; the solid texture is
    // evaluated at them.
    const bool needs_position = solid || !vector_shading;
    fragment::ShadeParams shade_params;
    if (vector_shading) {
        fragment::ShadeParams& sp = shade_params;
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) sp.eye_to_world[3 * c + r] = eye_to_world[c][r];
        // ray_eye = (((x + 1/2) / W * 2 - 1) tan_half aspect, (1 - (y + 1/2) / H * 2) tan_half, -1).
        const double rdx = 2.0 * tan_half * aspect / W, rdy = -2.0 * tan_half / H;
        sp.ray_dx = static_cast<float>(rdx);
        sp.ray_x0 = static_cast<float>(0.5 * rdx - tan_half * aspect);
        sp.ray_dy = static_cast<float>(rdy);
        sp.ray_y0 = static_cast<float>(tan_half + 0.5 * rdy);
        sp.to_light = to_light;
        sp.ka = o.material.ka, sp.kd = o.material.kd, sp.ks = o.material.ks,
        sp.shininess = o.material.shininess;
        sp.phong = o.texture_mode == TextureMode::Modulate && o.shading == Shading::Phong;
        sp.solid = solid;
        sp.texture = solid ? nullptr : scene.texture;
        sp.filter = o.filter;
        sp.ground_albedo = kGroundAlbedo;
    }

    // Every pixel is written by the thread that draws its tile, right after the scan
    // conversion of the tile, while its depth and triangle ids and its triangles are in cache.
    if (out.width() != W || out.height() != H || out.channels() != 4) out = Image::uninitialized(W, H, 4);
    const TileDone shade_tile = [&](int x0, int y0, int x1, int y1) {
        TileScratchLease lease;
        TileScratch& ts = lease.get();
        fragment::Fragments& frags = ts.frags;
        UninitVector<float>& records = ts.records;
        std::vector<uint32_t>& slot_source = ts.slot_source;
        std::vector<TileScratch::CachedSlot>& slot_cache = ts.slot_cache;
        std::unique_ptr<EvalContext> ctx;
        if (solid) ctx = std::make_unique<EvalContext>(*scene.solid.program);
        std::vector<float>& bx = ts.bx;
        std::vector<float>& by = ts.by;
        std::vector<float>& bz = ts.bz;
        size_t n = 0;
        records.clear();
        slot_source.clear();
        for (auto& c : slot_cache) c.id = kNoTriangle;
        // The covered pixels (their triangle first held in `slot`), then a record for each
        // triangle seen. The triangles and their vertices are fetched ahead of their use:
        // the tile meets them out of memory order.
        for (int y = y0; y < y1; ++y) {
            const uint32_t* ids = buf.triangle.data() + static_cast<size_t>(y) * W;
            for (int x = x0; x < x1; ++x) {
                const uint32_t id = ids[x];
                if (id == kNoTriangle) continue;
                frags.x[n] = x;
                frags.y[n] = y;
                frags.slot[n] = static_cast<int32_t>(id);
                ++n;
            }
        }
        constexpr size_t kAheadTriangle = 16, kAheadVertices = 8;
        for (size_t k = 0; k < n; ++k) {
            if (k + kAheadTriangle < n)
                __builtin_prefetch(&tris[static_cast<uint32_t>(frags.slot[k + kAheadTriangle])]);
            if (k + kAheadVertices < n) {
                const uint32_t* v =
                    &mesh.indices[3 *
                                  static_cast<size_t>(
                                      tris[static_cast<uint32_t>(frags.slot[k + kAheadVertices])].source)];
                __builtin_prefetch(v);
            }
            const auto id = static_cast<uint32_t>(frags.slot[k]);
            TileScratch::CachedSlot& cached = slot_cache[TileScratch::cache_index(id)];
            if (cached.id != id) {
                const RasterTriangle& t = tris[id];
                const uint32_t* v = &mesh.indices[3 * static_cast<size_t>(t.source)];
                glm::vec3 p[3], nv[3];
                glm::vec2 uv[3];
                glm::vec4 tv[3];
                for (int c = 0; c < 3; ++c) {
                    if (needs_position) p[c] = mesh.positions[v[c]];
                    nv[c] = mesh.normals[v[c]];
                    uv[c] = mesh.uvs[v[c]];
                    if (needs_tangent) tv[c] = mesh.tangents[v[c]];
                }
                cached = {id, static_cast<int32_t>(slot_source.size())};
                records.resize(records.size() + fragment::kRecordFloats);
                fragment::make_record(SourcePlanes(t, o.perspective_correct), needs_position ? p : nullptr,
                                      nv, uv, needs_tangent ? tv : nullptr,
                                      t.source >= scene.ground_first_triangle,
                                      records.data() + records.size() - fragment::kRecordFloats);
                slot_source.push_back(t.source);
            }
            frags.slot[k] = cached.slot;
        }
        frags.n = n;
        fragment::interpolate(records.data(), frags, needs_position, needs_tangent);
        // The solid texture, in blocks of the tile's fragments (padded to the SIMD
        // granule by repeating the last point, as the bake does).
        if (solid && n > 0) {
            for (size_t s = 0; s < n; s += kMaxBlock) {
                const size_t m = std::min(kMaxBlock, n - s);
                const size_t padded = noise::pad_to_granule(m);
                bx.resize(padded);
                by.resize(padded);
                bz.resize(padded);
                for (size_t i = 0; i < padded; ++i) {
                    const size_t k = s + std::min(i, m - 1);
                    bx[i] = frags.attr[fragment::kPx][k], by[i] = frags.attr[fragment::kPy][k],
                    bz[i] = frags.attr[fragment::kPz][k];
                }
                const Block blk = ctx->block(bx.data(), by.data(), bz.data(), padded);
                const Value val = ctx->input(scene.solid.output->source, blk);
                std::copy_n(val.plane(0), m, frags.solid_r + s);
                std::copy_n(val.plane(1), m, frags.solid_g + s);
                std::copy_n(val.plane(2), m, frags.solid_b + s);
            }
        }
        if (vector_shading) {
            fragment::shade(shade_params, frags);
            if (!has_environment) {
                // Transparent black, then the fragments' colours.
                for (int y = y0; y < y1; ++y) std::fill_n(out.pixel(x0, y), 4 * (x1 - x0), 0.0f);
                float* const pixels = out.data();
                for (size_t k = 0; k < n; ++k) {
                    float* px = pixels + (static_cast<size_t>(frags.y[k]) * W + frags.x[k]) * 4;
                    px[0] = frags.r[k], px[1] = frags.g[k], px[2] = frags.b[k], px[3] = 1.0f;
                }
                return;
            }
        }
        // The fragments in the order of the tile's pixels.
        auto fragment_at = [&](size_t k) {
            using namespace fragment;
            Fragment f;
            const auto a = [&](int attribute) { return frags.attr[attribute][k]; };
            f.p = {a(kPx), a(kPy), a(kPz)};
            f.n = {a(kNx), a(kNy), a(kNz)};
            if (needs_tangent) f.tangent = {a(kTx), a(kTy), a(kTz), a(kTw)};
            f.uv = {a(kU), a(kV)};
            f.duv_dx = {frags.dudx[k], frags.dvdx[k]};
            f.duv_dy = {frags.dudy[k], frags.dvdy[k]};
            if (solid) f.solid = {frags.solid_r[k], frags.solid_g[k], frags.solid_b[k]};
            f.source = slot_source[static_cast<size_t>(frags.slot[k])];
            return f;
        };
        // Shading.
        size_t next = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                float* px = out.pixel(x, y);
                const bool covered = next < n && frags.y[next] == y && frags.x[next] == x;
                if (covered && vector_shading) {
                    px[0] = frags.r[next], px[1] = frags.g[next], px[2] = frags.b[next], px[3] = 1.0f;
                    ++next;
                    continue;
                }
                if (!covered && !has_environment) {  // transparent black
                    px[0] = px[1] = px[2] = px[3] = 0.0f;
                    continue;
                }
                const glm::vec3 ray_eye(static_cast<float>(((x + 0.5) / W * 2.0 - 1.0) * tan_half * aspect),
                                        static_cast<float>((1.0 - (y + 0.5) / H * 2.0) * tan_half), -1.0f);
                const glm::vec3 ray = glm::normalize(eye_to_world * ray_eye);
                if (!covered) {  // the environment as the background
                    const glm::vec3 c = scene.environment->lookup(ray);
                    px[0] = c.r, px[1] = c.g, px[2] = c.b, px[3] = 1.0f;
                    continue;
                }
                const Fragment f = fragment_at(next++);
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
                        const glm::vec4 s =
                            scene.normal_map->sample(f.uv, f.duv_dx, f.duv_dy, o.filter, o.max_anisotropy);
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
                    const float lit =
                        scene.shadows && ndl > 0.0f ? scene.shadows->lit(f.p, face_normals[f.source]) : 1.0f;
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
    };
    rasterize(tris, W, H, scr.raster, o.threads, false, &shade_tile);
}

}  // namespace texgraph
