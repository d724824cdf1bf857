#pragma once
// Physically based shading for the preview: the metallic-roughness model of glTF 2.0
// (Appendix B of its specification) and an image-based light made from an environment map.
//
// Common principles:
// - Every colour is linear. Directions are unit vectors in world space; n is the shading
//   normal, v points to the eye, l to the light, h = normalize(l + v).
// - Material: base colour c, metallic m, perceptual roughness r in [0, 1] (clamped to
//   kMinRoughness so a mirror highlight stays finite), alpha = r^2,
//   F0 = mix(0.04, c, m), diffuse colour c_diff = mix(c, 0, m).
// - Specular BRDF: D * V * F with GGX's D = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2), Smith's
//   height-correlated visibility V = 0.5 / (n.l sqrt((n.v)^2 (1 - a^2) + a^2) +
//   n.v sqrt((n.l)^2 (1 - a^2) + a^2)) (which holds the 1 / (4 n.l n.v) of Cook-Torrance)
//   and Schlick's F = F0 + (1 - F0) (1 - v.h)^5. Diffuse: (1 - F) c_diff / pi (Lambert).
// - Deterministic: no random numbers (low-discrepancy sequences), the same bits for any
//   thread count. Every object here is immutable after construction and may be read by
//   any number of threads.

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "raster/envmap.hpp"

namespace texgraph {

inline constexpr float kPbrPi = 3.14159265358979f;
/// The smallest perceptual roughness shaded: GGX's D grows as 1 / alpha^2 at n.h = 1.
inline constexpr float kMinRoughness = 0.03f;

/// GGX (Trowbridge-Reitz) normal distribution for alpha = roughness^2.
float ggx_distribution(float n_dot_h, float alpha);
/// Smith's height-correlated visibility for GGX (the masking-shadowing term divided by
/// 4 n.l n.v).
float smith_visibility(float n_dot_v, float n_dot_l, float alpha);
/// Schlick's Fresnel.
glm::vec3 schlick_fresnel(glm::vec3 f0, float v_dot_h);

/// glTF's metallic-roughness inputs, and what the BRDF derives from them.
struct PbrSurface {
    glm::vec3 base_color{1.0f};
    float metallic = 0.0f;
    float roughness = 0.5f;  // perceptual, clamped to [kMinRoughness, 1] by the BRDF
    glm::vec3 f0() const { return glm::mix(glm::vec3(0.04f), base_color, metallic); }
    glm::vec3 diffuse_color() const { return base_color * (1.0f - metallic); }
};

/// The BRDF times n.l for light from l seen from v: f(l, v) (n.l), 0 below the horizon.
glm::vec3 pbr_direct(const PbrSurface& s, glm::vec3 n, glm::vec3 v, glm::vec3 l);

/// The split-sum BRDF table (Karis 2013): for n.v and roughness, the scale A and bias B of
/// the directional albedo of the specular lobe, E(F0) = F0 A + B, integrated once (512
/// Hammersley samples of GGX per entry, on a 32 x 32 grid) and read bilinearly.
class BrdfLut {
public:
    static const BrdfLut& get();  // built on first use, thread-safe
    glm::vec2 lookup(float n_dot_v, float roughness) const;

private:
    BrdfLut();
    static constexpr int kSize = 32;
    std::array<glm::vec2, kSize * kSize> m_table{};
};

/// The light of an environment, prefiltered once per run for the split-sum approximation:
/// - diffuse: the irradiance E(n) / pi by its 9 spherical-harmonic coefficients
///   (Ramamoorthi and Hanrahan 2001; error under 3% for any environment, exact for a
///   uniform one);
/// - specular: the environment convolved with GGX lobes about the reflection direction
///   (n = v = r, Karis 2013) for kLevels roughness values 0, 0.2, ..., 1, in latitude-
///   longitude maps of 128 x 64 texels (64 samples each, read from a 128 x 64 average of
///   the environment), interpolated in roughness; roughness 0 reads the environment
///   itself.
class ImageBasedLight {
public:
    /// A uniform environment of radiance `radiance`.
    explicit ImageBasedLight(glm::vec3 radiance);
    /// Prefilters `env` (which must outlive this object; kind None is black).
    explicit ImageBasedLight(const EnvironmentMap& env, int threads = 0);

    /// The irradiance about n divided by pi: a white Lambert surface's radiance.
    glm::vec3 diffuse(glm::vec3 n) const;
    /// The environment's radiance filtered by a GGX lobe of `roughness` about r.
    glm::vec3 specular(glm::vec3 r, float roughness) const;
    /// The SH coefficients (L00, L1-1, L10, L11, L2-2, ..., L22) of the radiance.
    const std::array<glm::vec3, 9>& sh() const { return m_sh; }

    static constexpr int kLevels = 6;
    static constexpr int kWidth = 128, kHeight = 64;

private:
    glm::vec3 level_lookup(int level, glm::vec3 r) const;
    const EnvironmentMap* m_env = nullptr;
    bool m_uniform = false;
    glm::vec3 m_radiance{0.0f};
    std::array<glm::vec3, 9> m_sh{};
    std::vector<std::vector<glm::vec3>> m_levels;  // levels 1 .. kLevels - 1 (0: the map)
};

/// The image-based light reflected towards v: diffuse (1 - E) c_diff E_d(n) plus specular
/// with Fdez-Aguera's (2019) multiple-scattering term, so that a white furnace reflects 1
/// at any roughness. `ao` scales both.
glm::vec3 pbr_ambient(const PbrSurface& s, glm::vec3 n, glm::vec3 v, const ImageBasedLight& ibl, float ao);

}  // namespace texgraph
