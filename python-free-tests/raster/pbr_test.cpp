// Physically based shading against analytic truth: the BRDF's terms against their
// textbook forms, energy in a white furnace, the Cook-Torrance peak of a metal and a
// dielectric under one directional light.

#include <gtest/gtest.h>

#include <cmath>

#include "mesh/mesh.hpp"
#include "raster/camera.hpp"
#include "raster/envmap.hpp"
#include "raster/pbr.hpp"
#include "raster/render.hpp"

namespace texgraph {
namespace {

// GGX and Smith's height-correlated G2 in their slope (tan) forms (Heitz 2014), written
// independently of the renderer's algebraic forms.
double ggx_tan_form(double cos_h, double alpha) {
    const double tan2 = (1.0 - cos_h * cos_h) / (cos_h * cos_h);
    const double a2 = alpha * alpha;
    const double c4 = cos_h * cos_h * cos_h * cos_h;
    return 1.0 / (M_PI * a2 * c4 * (1.0 + tan2 / a2) * (1.0 + tan2 / a2));
}
double smith_lambda(double cos_t, double alpha) {
    const double tan2 = (1.0 - cos_t * cos_t) / (cos_t * cos_t);
    return (-1.0 + std::sqrt(1.0 + alpha * alpha * tan2)) / 2.0;
}

TEST(RasterPbr, BrdfTermsMatchTheirSlopeForms) {
    for (double alpha : {0.05, 0.2, 0.5, 1.0})
        for (double c : {0.1, 0.4, 0.7, 0.95, 1.0}) {
            EXPECT_NEAR(ggx_distribution(static_cast<float>(c), static_cast<float>(alpha)),
                        ggx_tan_form(c, alpha), 2e-4 * ggx_tan_form(c, alpha));
            for (double c2 : {0.2, 0.6, 1.0}) {
                const double g2 = 1.0 / (1.0 + smith_lambda(c, alpha) + smith_lambda(c2, alpha));
                const double v = g2 / (4.0 * c * c2);
                EXPECT_NEAR(smith_visibility(static_cast<float>(c), static_cast<float>(c2),
                                             static_cast<float>(alpha)),
                            v, 2e-4 * v);
            }
        }
    // Schlick: F0 at normal incidence, 1 at grazing.
    EXPECT_FLOAT_EQ(schlick_fresnel(glm::vec3(0.04f), 1.0f).x, 0.04f);
    EXPECT_FLOAT_EQ(schlick_fresnel(glm::vec3(0.04f), 0.0f).x, 1.0f);
}

TEST(RasterPbr, BrdfIsReciprocal) {
    const glm::vec3 n(0, 0, 1);
    PbrSurface s;
    s.base_color = {0.7f, 0.4f, 0.2f};
    s.metallic = 0.3f;
    s.roughness = 0.4f;
    const glm::vec3 a = glm::normalize(glm::vec3(0.5f, 0.1f, 0.8f)),
                    b = glm::normalize(glm::vec3(-0.3f, 0.6f, 0.5f));
    const glm::vec3 fab = pbr_direct(s, n, a, b) / b.z, fba = pbr_direct(s, n, b, a) / a.z;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(fab[k], fba[k], 1e-5f * fab[k]);
}

TEST(RasterPbr, MetallicRoughnessIsGltfs) {
    PbrSurface s;
    s.base_color = {0.8f, 0.5f, 0.1f};
    s.metallic = 0.25f;
    const glm::vec3 f0 = s.f0(), diff = s.diffuse_color();
    EXPECT_FLOAT_EQ(f0.x, 0.04f + (0.8f - 0.04f) * 0.25f);
    EXPECT_FLOAT_EQ(diff.y, 0.5f * 0.75f);
}

// The covered pixels of a unit sphere seen from +z (64 x 64).
struct SphereFrame {
    Image image;
    float min = 1e9f, max = -1e9f;
    int covered = 0;
};
SphereFrame render_sphere(const Scene& base, const RenderOptions& o) {
    static const Mesh sphere = make_sphere(96, 48);
    Scene scene = base;
    scene.mesh = &sphere;
    Camera cam;
    cam.position = {0.0f, 0.0f, 3.2f};
    SphereFrame f{render(scene, cam, o)};
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            const float* p = f.image.pixel(x, y);
            if (p[3] == 0.0f) continue;
            ++f.covered;
            for (int k = 0; k < 3; ++k) f.min = std::min(f.min, p[k]), f.max = std::max(f.max, p[k]);
        }
    return f;
}

// A white furnace: albedo 1 under a uniform white sky reflects 1 everywhere, dielectric or
// metal, smooth or rough. Single-scattering GGX alone loses up to 1 - (A + B) of it at
// high roughness (69% at roughness 1 facing the eye, checked below), which the multiple-
// scattering term returns. The tolerance, 0.5%, bounds the split-sum table's error (512
// samples an entry, read bilinearly) and the sky's SH projection; measured: 1e-4.
TEST(RasterPbr, WhiteFurnaceReflectsOneAtEveryRoughness) {
    constexpr float kTolerance = 0.005f;
    // The same sky as a uniform light and as a prefiltered cube map (SH and GGX levels).
    Image white(8, 8, 3);
    for (size_t i = 0; i < white.size(); ++i) white.data()[i] = 1.0f;
    EnvironmentMap env;
    env.kind = EnvironmentMap::Kind::Cube;
    for (auto& face : env.faces) face = Texture(white, WrapMode::Clamp);
    const ImageBasedLight uniform(glm::vec3(1.0f)), cube(env);
    for (const ImageBasedLight* ibl : {&uniform, &cube})
        for (float metallic : {0.0f, 1.0f})
            for (float roughness : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
                SCOPED_TRACE(testing::Message() << (ibl == &cube ? "cube" : "uniform") << " metallic "
                                                << metallic << " roughness " << roughness);
                Scene scene;
                scene.ibl = ibl;
                RenderOptions o;
                o.width = o.height = 64;
                o.shading = Shading::Pbr;
                o.light_intensity = 0.0f;
                o.metallic = metallic;
                o.roughness = roughness;
                const SphereFrame f = render_sphere(scene, o);
                EXPECT_GT(f.covered, 1500);
                EXPECT_NEAR(f.min, 1.0f, kTolerance);
                EXPECT_NEAR(f.max, 1.0f, kTolerance);
            }
    // What the compensation is for: rough single-scattering GGX keeps well under 1. At
    // alpha = 1 and n.v = 1, D = 1 / pi and the lobe's directional albedo is
    // int_0^{pi/4} 2 G2(2 theta) cos(theta) sin(theta) dtheta with G2 = 2 cos(2 theta) /
    // (1 + cos(2 theta)): 0.307 (by the midpoint rule below).
    double e = 0;
    constexpr int kSteps = 4096;
    for (int i = 0; i < kSteps; ++i) {
        const double t = (i + 0.5) / kSteps * M_PI / 4, c2 = std::cos(2 * t);
        e += 2 * (2 * c2 / (1 + c2)) * std::cos(t) * std::sin(t) * (M_PI / 4 / kSteps);
    }
    const glm::vec2 ab = BrdfLut::get().lookup(1.0f, 1.0f);
    EXPECT_NEAR(ab.x + ab.y, e, 0.005);
    const glm::vec2 smooth = BrdfLut::get().lookup(1.0f, 0.1f);
    EXPECT_NEAR(smooth.x + smooth.y, 1.0f, 0.01f);
}

// One directional light along the view axis onto a plane facing the eye: at the frame's
// centre n = v = l = h, where Cook-Torrance is F0 D V with D = 1 / (pi alpha^2) and
// V = 1 / 4, so pi * f * (n.l) = F0 / (4 alpha^2) (+ (1 - F0) c_diff for Lambert).
TEST(RasterPbr, PeakUnderOneLightIsCookTorrances) {
    const Mesh plane = make_plane(1);
    Scene scene;
    scene.mesh = &plane;
    Camera cam;
    cam.position = {0.0f, 2.0f, 0.0f};
    cam.target = {0.0f, 0.0f, 0.0f};
    RenderOptions o;
    o.width = o.height = 65;  // odd: the centre pixel's ray is the axis
    o.shading = Shading::Pbr;
    o.light_dir = {0.0f, -1.0f, 0.0f};
    const struct {
        glm::vec3 base;
        float metallic, roughness;
    } cases[] = {{{0.9f, 0.6f, 0.3f}, 1.0f, 0.5f},
                 {{0.9f, 0.6f, 0.3f}, 1.0f, 0.3f},
                 {{0.5f, 0.5f, 0.5f}, 0.0f, 0.5f},
                 {{0.2f, 0.4f, 0.8f}, 0.0f, 0.2f}};
    Image tex(1, 1, 3);
    for (const auto& c : cases) {
        SCOPED_TRACE(testing::Message() << "metallic " << c.metallic << " roughness " << c.roughness);
        tex.pixel(0, 0)[0] = c.base.r, tex.pixel(0, 0)[1] = c.base.g, tex.pixel(0, 0)[2] = c.base.b;
        const Texture t(tex, WrapMode::Clamp);
        scene.texture = &t;
        o.metallic = c.metallic;
        o.roughness = c.roughness;
        const Image img = render(scene, cam, o);
        const float* p = img.pixel(32, 32);
        ASSERT_EQ(p[3], 1.0f);
        const float alpha = c.roughness * c.roughness;
        for (int k = 0; k < 3; ++k) {
            const float f0 = 0.04f + (c.base[k] - 0.04f) * c.metallic;
            const float expected =
                f0 / (4.0f * alpha * alpha) + (1.0f - f0) * c.base[k] * (1.0f - c.metallic);
            EXPECT_NEAR(p[k], expected, 1e-4f * expected) << "channel " << k;
        }
        // Away from the peak the highlight falls off (a metal has no diffuse floor).
        EXPECT_LT(img.pixel(2, 2)[0], (c.metallic == 1.0f ? 0.5f : 1.0f) * p[0]);
    }
}

}  // namespace
}  // namespace texgraph
