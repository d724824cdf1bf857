// The vector fragment stage (raster/fragment_simd.hpp) against the per-fragment shading it
// stands in for (RenderOptions::vector_shading off), on every instruction set compiled in:
// filters, wrap modes (uv far outside [0, 1], sides that are not powers of two), shading
// modes, perspective correction, the ground and a solid texture.
//
// Tolerance: the two take the same formulas in other arithmetic (single-precision planes
// against double-precision barycentrics, Highway's log2 for the level of detail, the specular
// power by squaring), so values may differ by 1e-3 in general. Where the level of detail sits
// on a boundary (a level chosen by rounding, a texel edge under nearest), a pixel may take the
// neighbouring texel or level: at most 0.5% of the values may differ by more, and the mean
// difference stays under 1e-4.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "mesh/mesh.hpp"
#include "noise/simd.hpp"
#include "raster/render.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

Image pattern(int w, int h) {
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            const bool c = ((x / 4) + (y / 4)) & 1;
            p[0] = c ? 0.9f : 0.1f, p[1] = static_cast<float>(x) / w,
            p[2] = static_cast<float>((x * 7 + y * 3) % 11) / 10;
        }
    return img;
}

struct Case {
    std::string name;
    TextureFilter filter = TextureFilter::Trilinear;
    WrapMode wrap = WrapMode::Repeat;
    int tex_w = 64, tex_h = 64;
    Shading shading = Shading::Phong;
    TextureMode mode = TextureMode::Modulate;
    bool perspective = true;
    bool ground = false;
    bool solid = false;
    float shininess = 32.0f;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

Image render_case(const Case& c, bool vector_shading, int threads = 0) {
    static const std::unique_ptr<Program> marble = [] {
        std::ifstream in(std::string(test::source_dir()) + "/samples/marble.json");
        std::stringstream text;
        text << in.rdbuf();
        return test::compile_ok(text.str());
    }();
    Mesh mesh = make_sphere(40, 20);
    // uv from -1.3 to 2.2: every wrap mode folds.
    for (auto& uv : mesh.uvs) uv = uv * 3.5f - 1.3f;
    Scene scene;
    if (c.ground) {
        scene.ground_first_triangle = mesh.triangle_count();
        add_ground(mesh, {0.0f, -1.001f, 0.0f}, 2.0f);
    }
    const Texture tex(pattern(c.tex_w, c.tex_h), c.wrap);
    scene.mesh = &mesh;
    scene.texture = &tex;
    if (c.solid) scene.solid = {marble.get(), &marble->outputs()[0]};
    Camera cam;
    cam.position = {0.3f, 1.6f, 2.6f};
    RenderOptions o;
    o.width = 120;
    o.height = 100;
    o.threads = threads;
    o.filter = c.filter;
    o.shading = c.shading;
    o.texture_mode = c.mode;
    o.perspective_correct = c.perspective;
    o.material.shininess = c.shininess;
    o.vector_shading = vector_shading;
    return render(scene, cam, o);
}

class RasterFragments : public ::testing::TestWithParam<Case> {};

TEST_P(RasterFragments, VectorStageMatchesThePerFragmentShadingOnEveryTarget) {
    const Case& c = GetParam();
    const Image reference = render_case(c, false);
    const auto targets = noise::simd_targets_available();
    for (size_t t = 0; t < targets.size(); ++t) {
        noise::simd_force_target(static_cast<int>(t));
        const Image vec = render_case(c, true);
        noise::simd_force_target(-1);
        ASSERT_EQ(vec.size(), reference.size());
        size_t far = 0, covered = 0;
        double sum = 0.0, worst = 0.0;
        for (size_t i = 0; i < vec.size(); ++i) {
            const double d = std::fabs(static_cast<double>(vec.data()[i]) - reference.data()[i]);
            sum += d;
            worst = std::max(worst, d);
            far += d > 1e-3;
        }
        for (int y = 0; y < 100; ++y)
            for (int x = 0; x < 120; ++x) {
                // The same pixels are covered (alpha is exact).
                ASSERT_EQ(vec.pixel(x, y)[3], reference.pixel(x, y)[3])
                    << targets[t] << " at " << x << ", " << y;
                covered += vec.pixel(x, y)[3] > 0;
            }
        EXPECT_GT(covered, 3000u) << targets[t];
        EXPECT_LE(far, vec.size() / 200) << targets[t] << ": " << far << " values differ by more than 1e-3";
        EXPECT_LT(sum / vec.size(), 1e-4) << targets[t] << ", worst " << worst;
    }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RasterFragments,
    ::testing::Values(Case{"trilinear_repeat"},
                      Case{"trilinear_clamp_npot", TextureFilter::Trilinear, WrapMode::Clamp, 48, 40},
                      Case{"trilinear_mirror_npot", TextureFilter::Trilinear, WrapMode::Mirror, 48, 40},
                      Case{"bilinear_mirror", TextureFilter::Bilinear, WrapMode::Mirror},
                      Case{"bilinear_repeat_npot", TextureFilter::Bilinear, WrapMode::Repeat, 30, 70},
                      Case{"nearest_repeat", TextureFilter::Nearest},
                      Case{"unlit_replace_ground", TextureFilter::Trilinear, WrapMode::Repeat, 64, 64,
                           Shading::Unlit, TextureMode::Replace, true, true},
                      Case{"phong_replace", TextureFilter::Trilinear, WrapMode::Repeat, 64, 64,
                           Shading::Phong, TextureMode::Replace},
                      Case{"affine_ground", TextureFilter::Trilinear, WrapMode::Repeat, 64, 64,
                           Shading::Phong, TextureMode::Modulate, false, true},
                      Case{"solid", TextureFilter::Trilinear, WrapMode::Repeat, 64, 64, Shading::Phong,
                           TextureMode::Modulate, true, false, true},
                      Case{"fractional_shininess", TextureFilter::Trilinear, WrapMode::Repeat, 64, 64,
                           Shading::Phong, TextureMode::Modulate, true, false, false, 10.5f}),
    [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

TEST(RasterFragments, VectorStageIsBitIdenticalForAnyThreadCount) {
    const Case c{"ground", TextureFilter::Trilinear, WrapMode::Repeat,      64,
                 64,       Shading::Phong,           TextureMode::Modulate, true,
                 true};
    const Image a = render_case(c, true, 1), b = render_case(c, true, 3);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
}

}  // namespace
}  // namespace texgraph
