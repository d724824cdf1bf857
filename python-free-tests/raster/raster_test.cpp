// The rasterizer against analytic truth: fill rule, clipping, perspective-correct
// interpolation against a ray-cast, mip-mapped minification, cube-map faces, shadows,
// determinism.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "mesh/mesh.hpp"
#include "raster/camera.hpp"
#include "raster/envmap.hpp"
#include "raster/raster.hpp"
#include "raster/render.hpp"
#include "raster/sampler.hpp"
#include "raster/shadow.hpp"

namespace texgraph {
namespace {

// Clip position (w = 1) of screen point (sx, sy) in pixels of a w x h target.
glm::vec4 screen_point(double sx, double sy, int w, int h) {
    return {static_cast<float>(sx / w * 2 - 1), static_cast<float>(1 - sy / h * 2), 0.0f, 1.0f};
}

// Pixels covered by each triangle on its own (no depth test between them).
std::vector<int> coverage(const std::vector<std::array<glm::dvec2, 3>>& tris, int w, int h) {
    std::vector<int> count(static_cast<size_t>(w) * h, 0);
    for (const auto& t : tris) {
        std::vector<RasterTriangle> rt;
        clip_and_setup(screen_point(t[0].x, t[0].y, w, h), screen_point(t[1].x, t[1].y, w, h),
                       screen_point(t[2].x, t[2].y, w, h), 0, w, h, rt);
        const RasterBuffer b = rasterize(rt, w, h, 1);
        for (size_t i = 0; i < count.size(); ++i) count[i] += b.triangle[i] != kNoTriangle;
    }
    return count;
}

TEST(RasterFillRule, TriangleCoversItsPixelCentres) {
    // Legs on the top and left edges: the centres (i + 1/2, j + 1/2) strictly inside are
    // those with i + j < 7, and the 8 centres on the hypotenuse (a bottom-right edge) are
    // left out: 7 + 6 + ... + 1 = 28.
    const auto c = coverage({{glm::dvec2(0, 0), glm::dvec2(8, 0), glm::dvec2(0, 8)}}, 16, 16);
    int total = 0;
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            total += c[static_cast<size_t>(j) * 16 + i];
            EXPECT_EQ(c[static_cast<size_t>(j) * 16 + i], i + j < 7 ? 1 : 0) << i << "," << j;
        }
    EXPECT_EQ(total, 28);
    // The same triangle mirrored so the hypotenuse is a top-left edge: its centres count.
    const auto m = coverage({{glm::dvec2(8, 8), glm::dvec2(0, 8), glm::dvec2(8, 0)}}, 16, 16);
    int mirrored = 0;
    for (int v : m) mirrored += v;
    EXPECT_EQ(mirrored, 8 * 9 / 2);  // i + j >= 7 inside [0, 8)^2: 36 centres
}

TEST(RasterFillRule, SharedEdgesDrawEachPixelOnce) {
    // A jittered grid of triangles whose edges pass through pixel centres and corners: every
    // pixel of the covered square is drawn exactly once, none outside.
    const int n = 8, w = 64, h = 64;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> jitter(-3, 3);
    std::vector<glm::dvec2> grid;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const bool border = i == 0 || j == 0 || i == n || j == n;
            // Half-pixel steps put many vertices (and so edges) exactly on pixel centres.
            grid.emplace_back(4 + 7 * i + (border ? 0 : jitter(rng) * 0.5),
                              4 + 7 * j + (border ? 0 : jitter(rng) * 0.5));
        }
    std::vector<std::array<glm::dvec2, 3>> tris;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const auto a = grid[static_cast<size_t>(j * (n + 1) + i)],
                       b = grid[static_cast<size_t>(j * (n + 1) + i + 1)];
            const auto c = grid[static_cast<size_t>((j + 1) * (n + 1) + i)],
                       d = grid[static_cast<size_t>((j + 1) * (n + 1) + i + 1)];
            tris.push_back({a, b, c});
            tris.push_back({b, d, c});
        }
    const auto cov = coverage(tris, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool inside = x >= 4 && x < 4 + 7 * n && y >= 4 && y < 4 + 7 * n;
            EXPECT_EQ(cov[static_cast<size_t>(y) * w + x], inside ? 1 : 0) << x << "," << y;
        }
}

// A camera pass of `mesh` through the public pipeline pieces.
struct Pass {
    glm::dmat4 m;
    std::vector<RasterTriangle> tris;
    RasterBuffer buf;
};
Pass camera_pass(const Mesh& mesh, const Camera& cam, int w, int h, int threads = 0) {
    Pass p;
    p.m = camera_matrix(cam, static_cast<double>(w) / h);
    std::vector<glm::vec4> clip;
    for (const auto& v : mesh.positions) clip.emplace_back(p.m * glm::dvec4(glm::dvec3(v), 1.0));
    p.tris = setup_triangles(clip, mesh.indices, w, h, threads);
    p.buf = rasterize(p.tris, w, h, threads);
    return p;
}

// The world ray through pixel centre (x + 1/2, y + 1/2).
glm::dvec3 pixel_ray(const Camera& cam, int w, int h, int x, int y) {
    const glm::dmat4 v = view_matrix(glm::dvec3(cam.position), glm::dvec3(cam.target));
    const double t = std::tan(cam.fov_deg * 3.14159265358979323846 / 360.0);
    const glm::dvec3 e(((x + 0.5) / w * 2 - 1) * t * w / h, (1 - (y + 0.5) / h * 2) * t, -1.0);
    return glm::normalize(glm::transpose(glm::dmat3(v)) * e);
}

TEST(RasterInterpolation, PerspectiveCorrectUvMatchesRayCast) {
    // The plane y = 0 (x, z in [-1, 1], u = (x + 1) / 2, v = (z + 1) / 2) seen at a grazing
    // angle: the uv at each pixel centre against the ray's hit point.
    const Mesh plane = make_plane(1);
    Camera cam;
    cam.position = {0.3f, 0.6f, 1.8f};
    cam.target = {0.0f, 0.0f, -0.4f};
    cam.fov_deg = 60.0f;
    const int w = 160, h = 120;
    const Pass p = camera_pass(plane, cam, w, h);
    double err_correct = 0, err_linear = 0;
    int covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const uint32_t id = p.buf.triangle[static_cast<size_t>(y) * w + x];
            if (id == kNoTriangle) continue;
            ++covered;
            const glm::dvec3 d = pixel_ray(cam, w, h, x, y);
            const glm::dvec3 hit = glm::dvec3(cam.position) + d * (-cam.position.y / d.y);
            const glm::dvec2 truth((hit.x + 1) / 2, (hit.z + 1) / 2);
            const RasterTriangle& t = p.tris[id];
            const uint32_t* v = &plane.indices[3 * t.source];
            for (bool persp : {true, false}) {
                const glm::vec3 b = source_barycentrics(t, x + 0.5, y + 0.5, persp);
                const glm::dvec2 uv =
                    glm::dvec2(b.x * plane.uvs[v[0]] + b.y * plane.uvs[v[1]] + b.z * plane.uvs[v[2]]);
                (persp ? err_correct : err_linear) =
                    std::max(persp ? err_correct : err_linear, glm::length(uv - truth));
            }
        }
    EXPECT_GT(covered, w * h / 4);
    EXPECT_LT(err_correct, 1e-3);
    EXPECT_GT(err_linear, 0.05);  // the screen-space artifact is large
}

TEST(RasterClipping, TriangleCrossingTheNearPlaneIsCutNotLost) {
    // A floor y = -1 from z = +20 (behind the eye) to z = -20, eye at the origin looking
    // along -Z: each pixel is covered exactly when its ray hits the floor in front.
    Mesh floor;
    floor.positions = {{-20, -1, 20}, {20, -1, 20}, {20, -1, -20}, {-20, -1, -20}};
    floor.indices = {0, 1, 2, 0, 2, 3};
    Camera cam;
    cam.position = {0, 0, 0};
    cam.target = {0, 0, -1};
    cam.fov_deg = 70;
    cam.near_plane = 0.1f;
    cam.far_plane = 100.0f;
    const int w = 96, h = 64;
    const Pass p = camera_pass(floor, cam, w, h);
    int mismatches = 0, covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = pixel_ray(cam, w, h, x, y);
            const double t = d.y < 0 ? -1.0 / d.y : -1.0;
            const glm::dvec3 hit = d * t;
            const bool truth = t > 0 && std::abs(hit.x) < 20 && std::abs(hit.z) < 20 && -hit.z * 1.0 < 100.0;
            const bool drawn = p.buf.triangle[static_cast<size_t>(y) * w + x] != kNoTriangle;
            covered += drawn;
            mismatches += truth != drawn;
        }
    EXPECT_GT(covered, w * h / 4);
    EXPECT_LE(mismatches, w / 8);  // at most a few centres on the far edge differ
    // Every vertex of the clipped pieces is in front of the eye.
    for (const auto& t : p.tris)
        for (float iw : t.inv_w) EXPECT_TRUE(iw > 0 && std::isfinite(iw));
}

TEST(RasterClipping, TriangleWhollyBehindTheEyeIsDropped) {
    std::vector<RasterTriangle> out;
    clip_and_setup({0, 0, 2, -1}, {1, 0, 2, -1}, {0, 1, 2, -1}, 0, 8, 8, out);
    EXPECT_TRUE(out.empty());
    // One vertex behind the eye, two in front: cut into a polygon, all its w > 0.
    clip_and_setup({0, 0, -0.5f, 1}, {0.5f, 0, -0.5f, 1}, {0, 0.5f, 3, -2}, 0, 8, 8, out);
    EXPECT_GE(out.size(), 1u);
    for (const auto& t : out)
        for (float iw : t.inv_w) EXPECT_TRUE(iw > 0 && std::isfinite(iw));
}

Image checker(int size, int square) {
    Image img(size, size, 1);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) img.pixel(x, y)[0] = ((x / square + y / square) & 1) ? 1.0f : 0.0f;
    return img;
}

TEST(RasterSampling, LevelOfDetailIsLog2OfTheLargerDerivative) {
    const Texture t(checker(64, 4), WrapMode::Repeat);
    EXPECT_EQ(t.levels(), 7);
    EXPECT_NEAR(t.lod({1.0f / 64, 0}, {0, 1.0f / 64}), 0.0f, 1e-6f);
    EXPECT_NEAR(t.lod({4.0f / 64, 0}, {0, 1.0f / 64}), 2.0f, 1e-6f);
    EXPECT_NEAR(t.lod({0, 0}, {3.0f / 64, 4.0f / 64}), std::log2(5.0f), 1e-6f);
}

TEST(RasterSampling, WrapModesAndBilinearMagnification) {
    Image img(2, 1, 1);
    img.pixel(1, 0)[0] = 1.0f;
    const Texture rep(img, WrapMode::Repeat), clamp(img, WrapMode::Clamp), mirror(img, WrapMode::Mirror);
    // Between the two texel centres: halfway.
    EXPECT_FLOAT_EQ(rep.bilinear(0, {0.5f, 0.5f}).r, 0.5f);
    // Left of texel 0's centre: repeat blends with texel 1, clamp and mirror stay at texel 0.
    EXPECT_FLOAT_EQ(rep.bilinear(0, {0.0f, 0.5f}).r, 0.5f);
    EXPECT_FLOAT_EQ(clamp.bilinear(0, {0.0f, 0.5f}).r, 0.0f);
    EXPECT_FLOAT_EQ(mirror.bilinear(0, {0.0f, 0.5f}).r, 0.0f);
    EXPECT_FLOAT_EQ(rep.nearest(0, {1.25f, 0.5f}).r, 0.0f);
    EXPECT_FLOAT_EQ(clamp.nearest(0, {1.25f, 0.5f}).r, 1.0f);
    EXPECT_FLOAT_EQ(mirror.nearest(0, {1.25f, 0.5f}).r, 1.0f);  // mirrored: texel 1 again
    EXPECT_FLOAT_EQ(mirror.nearest(0, {-0.25f, 0.5f}).r, 0.0f);
    EXPECT_FLOAT_EQ(rep.nearest(0, {1e12f, 0.5f}).r, rep.nearest(0, {1e12f, 0.5f}).r);  // no crash
}

TEST(RasterSampling, AnisotropicFilteringKeepsDetailAcrossALongFootprint) {
    // Horizontal stripes one texel high (constant along u), a footprint 8 texels long in u
    // and 1 in v: isotropic filtering takes lambda = 3 and greys the stripes; anisotropic
    // takes 8 samples at lambda = 0 along u, where the texture does not change.
    Image img(64, 64, 1);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) img.pixel(x, y)[0] = static_cast<float>(y & 1);
    const Texture t(img, WrapMode::Repeat);
    const glm::vec2 uv(0.3f, 5.5f / 64), dx(8.0f / 64, 0), dy(0, 1.0f / 64);
    EXPECT_NEAR(t.sample(uv, dx, dy, TextureFilter::Trilinear).r, 0.5f, 1e-6f);
    EXPECT_NEAR(t.sample(uv, dx, dy, TextureFilter::Trilinear, 16).r, 1.0f, 1e-6f);
    EXPECT_NEAR(t.sample(uv - glm::vec2(0, 1.0f / 64), dx, dy, TextureFilter::Trilinear, 16).r, 0.0f, 1e-6f);
    // Isotropic footprints are unchanged by the option.
    EXPECT_EQ(t.sample(uv, dy * 4.0f, glm::vec2(4.0f / 64, 0), TextureFilter::Trilinear, 16),
              t.sample(uv, dy * 4.0f, glm::vec2(4.0f / 64, 0), TextureFilter::Trilinear));
}

TEST(RasterSampling, RecedingCheckerIsGreyWithTrilinearAndAliasedWithNearest) {
    // A long floor tiled 200 times with a fine checker, seen at a grazing angle: far away a
    // pixel covers many squares, so the filtered colour is their mean (1/2); nearest picks
    // single texels, black or white.
    Mesh floor = make_plane(1);
    for (auto& p : floor.positions) p *= glm::vec3(50.0f, 1.0f, 50.0f);
    for (auto& uv : floor.uvs) uv *= 200.0f;
    const Texture tex(checker(64, 2), WrapMode::Repeat);
    Scene scene;
    scene.mesh = &floor;
    scene.texture = &tex;
    Camera cam;
    cam.position = {0, 1.0f, 50};
    cam.target = {0, 0.6f, 0};
    cam.fov_deg = 50;
    cam.near_plane = 0.05f;
    cam.far_plane = 200.0f;
    RenderOptions o;
    o.width = 128;
    o.height = 96;
    o.shading = Shading::Unlit;
    o.texture_mode = TextureMode::Replace;
    auto stats = [&](TextureFilter f, double& mean, double& dev) {
        o.filter = f;
        const Image img = render(scene, cam, o);
        double s = 0, s2 = 0;
        int n = 0;
        // The farthest rows of the floor: the first drawn rows from the top.
        int first = -1;
        for (int y = 0; y < o.height && first < 0; ++y)
            if (img.pixel(o.width / 2, y)[3] > 0) first = y;
        EXPECT_GE(first, 0);
        for (int y = first; y < first + 6; ++y)
            for (int x = 0; x < o.width; ++x) {
                if (img.pixel(x, y)[3] == 0) continue;
                const double v = img.pixel(x, y)[0];
                s += v, s2 += v * v, ++n;
            }
        mean = s / n;
        dev = std::sqrt(std::max(0.0, s2 / n - mean * mean));
    };
    double mean, dev;
    stats(TextureFilter::Trilinear, mean, dev);
    EXPECT_NEAR(mean, 0.5, 0.02);
    EXPECT_LT(dev, 0.03);
    stats(TextureFilter::Nearest, mean, dev);
    EXPECT_GT(dev, 0.4);  // pixels are 0 or 1
}

TEST(RasterEnvironment, CubeFaceForKnownDirections) {
    glm::vec2 uv;
    EXPECT_EQ(cube_face({-0.2f, 0.5f, -0.84f}, uv), CubeFace::NegZ);  // the lecture's example
    EXPECT_NEAR(uv.x, (0.2f / 0.84f + 1) / 2, 1e-6f);                 // sc = -x
    EXPECT_NEAR(uv.y, (-0.5f / 0.84f + 1) / 2, 1e-6f);                // tc = -y
    EXPECT_EQ(cube_face({1, 0, 0}, uv), CubeFace::PosX);
    EXPECT_EQ(uv, glm::vec2(0.5f, 0.5f));
    EXPECT_EQ(cube_face({1, 0.5f, -0.5f}, uv), CubeFace::PosX);  // sc = -z, tc = -y
    EXPECT_NEAR(uv.x, 0.75f, 1e-6f);
    EXPECT_NEAR(uv.y, 0.25f, 1e-6f);
    EXPECT_EQ(cube_face({-1, 0.2f, 0.5f}, uv), CubeFace::NegX);  // sc = +z
    EXPECT_NEAR(uv.x, 0.75f, 1e-6f);
    EXPECT_EQ(cube_face({0.5f, 1, 0.5f}, uv), CubeFace::PosY);  // sc = +x, tc = +z
    EXPECT_NEAR(uv.x, 0.75f, 1e-6f);
    EXPECT_NEAR(uv.y, 0.75f, 1e-6f);
    EXPECT_EQ(cube_face({0.5f, -1, 0.5f}, uv), CubeFace::NegY);  // tc = -z
    EXPECT_NEAR(uv.y, 0.25f, 1e-6f);
    EXPECT_EQ(cube_face({0.5f, 0, 1}, uv), CubeFace::PosZ);
    EXPECT_NEAR(uv.x, 0.75f, 1e-6f);
    EXPECT_STREQ(cube_face_name(CubeFace::NegY), "ny");
    // Sphere map: straight back at the viewer is the centre; straight up is the top.
    EXPECT_EQ(sphere_map_uv({0, 0, 1}), glm::vec2(0.5f, 0.5f));
    EXPECT_NEAR(sphere_map_uv({0, 1, 0}).y, 0.5f - 1 / (2 * std::sqrt(2.0f)), 1e-6f);
}

// A box [-0.5, 0.5] x [1, 2] x [-0.5, 0.5] (closed) over the floor y = 0, x and z in
// [-3, 3] (open).
Mesh box_over_floor() {
    Mesh scene = make_plane(4);
    for (auto& p : scene.positions) p *= 3.0f;
    const Mesh box = make_cube(1);
    const auto base = static_cast<uint32_t>(scene.positions.size());
    for (size_t i = 0; i < box.vertex_count(); ++i) {
        scene.positions.push_back(box.positions[i] * 0.5f + glm::vec3(0, 1.5f, 0));
        scene.normals.push_back(box.normals[i]);
        scene.uvs.push_back(box.uvs[i]);
        scene.tangents.push_back(box.tangents[i]);
    }
    for (uint32_t i : box.indices) scene.indices.push_back(base + i);
    return scene;
}

TEST(RasterShadow, BoxOverPlaneCastsItsFootprintStraightDown) {
    // A box [-0.5, 0.5] x [1, 2] x [-0.5, 0.5] over the floor y = 0 (x, z in [-3, 3]) under
    // a light travelling straight down: the floor is dark exactly under the box.
    const Mesh scene = box_over_floor();
    ShadowOptions so;
    so.resolution = 512;
    so.pcf = 1;
    const ShadowMap sm(scene, {0, -1, 0}, so);
    // A texel is 2 * r / 512 of the bounding sphere's radius (about 4.5): under 0.02.
    int wrong = 0, checked = 0;
    for (float x = -2.9f; x <= 2.9f; x += 0.05f)
        for (float z = -2.9f; z <= 2.9f; z += 0.05f) {
            const float edge = std::max(std::abs(x), std::abs(z));
            if (std::abs(edge - 0.5f) < 0.04f) continue;  // within two texels of the outline
            ++checked;
            const float lit = sm.lit({x, 0, z}, {0, 1, 0});
            wrong += lit != (edge > 0.5f ? 1.0f : 0.0f);
        }
    EXPECT_GT(checked, 10000);
    EXPECT_EQ(wrong, 0);
    // No acne: the lit box top and the floor far from the box are fully lit.
    EXPECT_EQ(sm.lit({0.1f, 2.0f, 0.2f}, {0, 1, 0}), 1.0f);
    // PCF softens the outline: a point on it is partly lit.
    so.pcf = 5;
    const ShadowMap soft(scene, {0, -1, 0}, so);
    const float half = soft.lit({0.5f, 0, 0.0f}, {0, 1, 0});
    EXPECT_GT(half, 0.0f);
    EXPECT_LT(half, 1.0f);
}

// No acne: on a convex mesh nothing shadows the side that faces the light, so every point
// of every triangle facing it is fully lit, at every slope up to the bias's cap (cos 0.1)
// and with the percentage-closer kernel's outer texels too.
TEST(RasterShadow, NoAcneOnTheLitSideOfAConvexMesh) {
    const Mesh sphere = make_sphere(96, 48);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (const glm::vec3 light :
         {glm::vec3(1.0f, -0.3f, 0.2f), glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(-0.4f, 0.5f, -0.77f)}) {
        for (int pcf : {1, 3, 5}) {
            SCOPED_TRACE(testing::Message()
                         << "light " << light.x << "," << light.y << "," << light.z << " pcf " << pcf);
            ShadowOptions so;
            so.resolution = 1024;
            so.pcf = pcf;
            const ShadowMap sm(sphere, light, so);
            const glm::vec3 to_light = -glm::normalize(light);
            int checked = 0, shadowed = 0;
            for (size_t t = 0; t < sphere.triangle_count(); ++t) {
                const glm::vec3 a = sphere.positions[sphere.indices[3 * t]],
                                b = sphere.positions[sphere.indices[3 * t + 1]],
                                c = sphere.positions[sphere.indices[3 * t + 2]];
                const glm::vec3 cr = glm::cross(b - a, c - a);
                if (glm::length(cr) < 1e-9f) continue;  // the poles' degenerate triangles
                const glm::vec3 n = glm::normalize(cr);
                if (glm::dot(n, to_light) < 0.1f) continue;
                for (int k = 0; k < 4; ++k) {
                    float s = u(rng), r = u(rng);
                    if (s + r > 1.0f) s = 1.0f - s, r = 1.0f - r;
                    ++checked;
                    shadowed += sm.lit(a + s * (b - a) + r * (c - a), n) < 1.0f;
                }
            }
            EXPECT_GT(checked, 10000);
            EXPECT_EQ(shadowed, 0) << "of " << checked;
        }
    }
}

TEST(RasterCulling, BackFacesOfClosedPartsAreDroppedFromOutside) {
    const Mesh sphere = make_sphere(64, 32);
    const ClosedParts closed = find_closed_parts(sphere);
    const glm::dmat4 vp = camera_matrix(Camera{}, 1.0);
    std::vector<glm::vec4> clip;
    for (const auto& p : sphere.positions) clip.emplace_back(vp * glm::dvec4(glm::dvec3(p), 1.0));
    const auto all = setup_triangles(clip, sphere.indices, 256, 256);
    const auto front = setup_triangles(clip, sphere.indices, 256, 256, 0, closed.side.data());
    // From 3.3 radii away the eye sees 35% of the sphere's area (a cap of height 1 - 1/3.3),
    // fewer of its triangles (they are smaller towards the poles).
    EXPECT_GT(front.size(), all.size() / 4);
    EXPECT_LT(front.size(), all.size() * 2 / 5);
    // Each kept triangle faces the eye: its outward normal points towards it (to rounding,
    // for the triangles seen edge-on at the outline).
    const glm::vec3 eye = Camera{}.position;
    for (const RasterTriangle& t : front) {
        const uint32_t* v = &sphere.indices[3 * t.source];
        const glm::vec3 a = sphere.positions[v[0]], b = sphere.positions[v[1]], c = sphere.positions[v[2]];
        EXPECT_GT(glm::dot(glm::cross(b - a, c - a), eye - a), -1e-4f) << t.source;
    }
    // The depth buffers are the same.
    const RasterBuffer ba = rasterize(all, 256, 256), bf = rasterize(front, 256, 256);
    EXPECT_EQ(0, std::memcmp(ba.depth.data(), bf.depth.data(), ba.depth.size() * sizeof(float)));
}

// Renders a size x size frame of `scene` without and with its closed parts, expects the
// same bits, and returns the second.
Image frame_with_and_without_culling(Scene scene, const ClosedParts& closed, const Camera& cam, int size) {
    RenderOptions o;
    o.width = o.height = size;
    scene.closed = nullptr;
    const Image a = render(scene, cam, o);
    scene.closed = &closed;
    Image b = render(scene, cam, o);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
    return b;
}

TEST(RasterCulling, ShadowMapsAndFramesAreTheSameWithoutBackFaces) {
    struct Case {
        const char* name;
        Mesh mesh;
        glm::vec3 light;
    };
    Case cases[] = {{"sphere", make_sphere(96, 48), {-0.4f, -1, -0.6f}},
                    {"torus", make_torus(64, 32), {0.3f, -1, 0.2f}},
                    {"box over floor", box_over_floor(), {0.2f, -1, 0.1f}}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const ClosedParts closed = find_closed_parts(c.mesh);
        ShadowOptions so;
        so.resolution = 512;
        const ShadowMap plain(c.mesh, c.light, so);
        so.closed = &closed;
        const ShadowMap culled(c.mesh, c.light, so);
        int differ = 0;
        for (int j = 0; j < 512; ++j)
            for (int i = 0; i < 512; ++i) differ += plain.depth(i, j) != culled.depth(i, j);
        EXPECT_EQ(differ, 0);

        Scene scene;
        scene.mesh = &c.mesh;
        scene.shadows = &plain;
        Camera cam;
        cam.position = {1.5f, 2.5f, 5.0f};
        (void)frame_with_and_without_culling(scene, closed, cam, 160);
    }
}

TEST(RasterCulling, NothingIsCulledWithTheEyeInsideAClosedPart) {
    Mesh room = make_cube(2);
    for (auto& p : room.positions) p *= 4.0f;
    const ClosedParts closed = find_closed_parts(room);
    Scene scene;
    scene.mesh = &room;
    Camera cam;
    cam.position = {0.5f, 0.3f, 1.0f};
    const Image b = frame_with_and_without_culling(scene, closed, cam, 64);
    int covered = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) covered += b.pixel(x, y)[3] > 0;
    EXPECT_EQ(covered, 64 * 64);  // the walls all round
}

TEST(RasterRender, BitIdenticalForAnyThreadCount) {
    const Mesh sphere = make_sphere(48, 24);
    const Texture tex(checker(64, 4), WrapMode::Repeat);
    Scene scene;
    scene.mesh = &sphere;
    scene.texture = &tex;
    ShadowOptions so;
    so.resolution = 256;
    so.threads = 1;
    const ShadowMap sm(sphere, {-0.4f, -1, -0.6f}, so);
    scene.shadows = &sm;
    Camera cam;
    RenderOptions o;
    o.width = 150;
    o.height = 130;
    o.threads = 1;
    const Image a = render(scene, cam, o);
    o.threads = 3;
    const Image b = render(scene, cam, o);
    so.threads = 4;
    const ShadowMap sm4(sphere, {-0.4f, -1, -0.6f}, so);
    scene.shadows = &sm4;
    const Image c = render(scene, cam, o);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(float)));
    int covered = 0;
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) covered += a.pixel(x, y)[3] > 0;
    EXPECT_GT(covered, o.width * o.height / 4);
}

TEST(RasterRender, GroundIsUntexturedGreyAndReceivesShadows) {
    Image img(8, 8, 3);
    for (size_t i = 0; i < img.size(); i += 3)
        img.data()[i] = 0.25f, img.data()[i + 1] = 0.5f, img.data()[i + 2] = 2.0f;
    const Texture tex(img, WrapMode::Clamp);
    Mesh mesh = make_sphere(48, 24);
    Scene scene;
    scene.ground_first_triangle = mesh.triangle_count();
    add_ground(mesh, {0.0f, -1.001f, 0.0f}, 2.0f);
    scene.mesh = &mesh;
    scene.texture = &tex;
    Camera cam;
    cam.position = {0.0f, 2.5f, 3.5f};
    RenderOptions o;
    o.width = o.height = 64;
    o.shading = Shading::Unlit;
    o.texture_mode = TextureMode::Replace;
    const Image flat = render(scene, cam, o);
    int sphere = 0, ground = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float* p = flat.pixel(x, y);
            if (p[3] == 0) continue;
            if (p[2] == 2.0f) {
                ++sphere;
            } else {
                ++ground;
                EXPECT_EQ(p[0], kGroundAlbedo);
                EXPECT_EQ(p[2], kGroundAlbedo);
            }
        }
    EXPECT_GT(sphere, 400);
    EXPECT_GT(ground, 800);
    // Light straight down: the unit sphere's shadow is the unit disc on the ground, where
    // only the ambient term remains (ka * 0.8); outside it the ground is lit by n.l = 1.
    ShadowOptions so;
    so.resolution = 512;
    so.pcf = 1;
    const ShadowMap sm(mesh, {0, -1, 0}, so);
    EXPECT_EQ(sm.lit({0.0f, -1.001f, 0.6f}, {0, 1, 0}), 0.0f);
    EXPECT_EQ(sm.lit({1.5f, -1.001f, 0.0f}, {0, 1, 0}), 1.0f);
    scene.shadows = &sm;
    scene.texture = nullptr;
    o.shading = Shading::Phong;
    o.texture_mode = TextureMode::Modulate;
    o.light_dir = {0, -1, 0};
    o.material.ks = 0.0f;
    const Image lit = render(scene, cam, o);
    int dark = 0, bright = 0, others = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float* p = lit.pixel(x, y);
            const float* f = flat.pixel(x, y);
            if (p[3] == 0 || f[2] == 2.0f) continue;  // not the ground
            const float a = o.material.ka * kGroundAlbedo, full = a + o.material.kd * kGroundAlbedo;
            // Hard shadows (pcf 1) and a flat ground: each pixel is one or the other.
            if (std::abs(p[0] - a) < 1e-6f)
                ++dark;
            else if (std::abs(p[0] - full) < 1e-5f)
                ++bright;
            else
                ++others;
        }
    EXPECT_EQ(others, 0);
    EXPECT_GT(dark, 50);
    EXPECT_GT(bright, 400);
}

TEST(RasterRender, UnlitReplaceIsTheSampledTexture) {
    // A constant texture: every covered pixel is exactly it, with no shading or tone mapping.
    Image img(8, 8, 3);
    for (size_t i = 0; i < img.size(); i += 3)
        img.data()[i] = 0.25f, img.data()[i + 1] = 0.5f, img.data()[i + 2] = 2.0f;
    const Texture tex(img, WrapMode::Clamp);
    const Mesh torus = make_torus(32, 16);
    Scene scene;
    scene.mesh = &torus;
    scene.texture = &tex;
    RenderOptions o;
    o.width = o.height = 64;
    o.shading = Shading::Unlit;
    o.texture_mode = TextureMode::Replace;
    const Image out = render(scene, Camera{}, o);
    int covered = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float* p = out.pixel(x, y);
            if (p[3] == 0) continue;
            ++covered;
            EXPECT_EQ(p[0], 0.25f);
            EXPECT_EQ(p[1], 0.5f);
            EXPECT_EQ(p[2], 2.0f);
        }
    EXPECT_GT(covered, 500);
}

}  // namespace
}  // namespace texgraph
