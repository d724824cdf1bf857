#include "raster/pbr.hpp"

#include <algorithm>
#include <cmath>

#include "parallel/parallel.hpp"

namespace texgraph {

using parallel::parallel_chunks;

namespace {

float clamp_roughness(float r) { return std::clamp(std::isfinite(r) ? r : 1.0f, kMinRoughness, 1.0f); }

// Van der Corput's radical inverse in base 2: the second coordinate of Hammersley's set.
float radical_inverse(uint32_t bits) {
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return static_cast<float>(bits) * 2.3283064365386963e-10f;
}

// A half vector drawn with density D(h) (n.h) about n (GGX importance sampling).
glm::vec3 sample_ggx(glm::vec2 xi, float alpha, glm::vec3 n) {
    const float phi = 2.0f * kPbrPi * xi.x;
    const float cos_t = std::sqrt((1.0f - xi.y) / (1.0f + (alpha * alpha - 1.0f) * xi.y));
    const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
    const glm::vec3 up = std::abs(n.z) < 0.999f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
    const glm::vec3 tx = glm::normalize(glm::cross(up, n));
    const glm::vec3 ty = glm::cross(n, tx);
    return glm::normalize(tx * (sin_t * std::cos(phi)) + ty * (sin_t * std::sin(phi)) + n * cos_t);
}

// Latitude-longitude maps: u = phi / 2pi about +y from +x towards +z, v = theta / pi from +y.
glm::vec3 latlong_direction(float u, float v) {
    const float phi = 2.0f * kPbrPi * u, theta = kPbrPi * v;
    return {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
}

glm::vec3 latlong_bilinear(const std::vector<glm::vec3>& map, int w, int h, glm::vec3 d) {
    float phi = std::atan2(d.z, d.x);
    if (phi < 0.0f) phi += 2.0f * kPbrPi;
    const float theta = std::acos(std::clamp(d.y, -1.0f, 1.0f));
    const float x = phi / (2.0f * kPbrPi) * w - 0.5f, y = theta / kPbrPi * h - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    auto at = [&](int i, int j) {
        i = ((i % w) + w) % w;  // longitude wraps, latitude clamps
        j = std::clamp(j, 0, h - 1);
        return map[static_cast<size_t>(j) * w + i];
    };
    const int i0 = static_cast<int>(fx), j0 = static_cast<int>(fy);
    return glm::mix(glm::mix(at(i0, j0), at(i0 + 1, j0), tx),
                    glm::mix(at(i0, j0 + 1), at(i0 + 1, j0 + 1), tx), ty);
}

// The 9 real spherical harmonics of band 0-2 at unit direction d.
std::array<float, 9> sh_basis(glm::vec3 d) {
    return {0.282095f,
            0.488603f * d.y,
            0.488603f * d.z,
            0.488603f * d.x,
            1.092548f * d.x * d.y,
            1.092548f * d.y * d.z,
            0.315392f * (3.0f * d.z * d.z - 1.0f),
            1.092548f * d.x * d.z,
            0.546274f * (d.x * d.x - d.y * d.y)};
}

}  // namespace

float ggx_distribution(float n_dot_h, float alpha) {
    const float a2 = alpha * alpha;
    const float d = n_dot_h * n_dot_h * (a2 - 1.0f) + 1.0f;
    return a2 / (kPbrPi * d * d);
}

float smith_visibility(float n_dot_v, float n_dot_l, float alpha) {
    const float a2 = alpha * alpha;
    const float gv = n_dot_l * std::sqrt(n_dot_v * n_dot_v * (1.0f - a2) + a2);
    const float gl = n_dot_v * std::sqrt(n_dot_l * n_dot_l * (1.0f - a2) + a2);
    const float sum = gv + gl;
    return sum > 0.0f ? 0.5f / sum : 0.0f;
}

glm::vec3 schlick_fresnel(glm::vec3 f0, float v_dot_h) {
    const float c = std::clamp(1.0f - v_dot_h, 0.0f, 1.0f);
    const float c2 = c * c;
    return f0 + (glm::vec3(1.0f) - f0) * (c2 * c2 * c);
}

glm::vec3 pbr_direct(const PbrSurface& s, glm::vec3 n, glm::vec3 v, glm::vec3 l) {
    const float n_dot_l = glm::dot(n, l);
    if (!(n_dot_l > 0.0f)) return glm::vec3(0.0f);
    const float r = clamp_roughness(s.roughness), alpha = r * r;
    // A normal map can turn n away from the eye: treat such a fragment as seen edge-on.
    const float n_dot_v = std::max(glm::dot(n, v), 1e-4f);
    const glm::vec3 h = glm::normalize(l + v);
    const float n_dot_h = std::max(glm::dot(n, h), 0.0f), v_dot_h = std::max(glm::dot(v, h), 0.0f);
    const glm::vec3 f = schlick_fresnel(s.f0(), v_dot_h);
    const glm::vec3 spec = f * (ggx_distribution(n_dot_h, alpha) * smith_visibility(n_dot_v, n_dot_l, alpha));
    const glm::vec3 diffuse = (glm::vec3(1.0f) - f) * s.diffuse_color() / kPbrPi;
    return (diffuse + spec) * n_dot_l;
}

const BrdfLut& BrdfLut::get() {
    static const BrdfLut lut;
    return lut;
}

BrdfLut::BrdfLut() {
    constexpr uint32_t kSamples = 512;
    for (int j = 0; j < kSize; ++j)
        for (int i = 0; i < kSize; ++i) {
            const float n_dot_v = std::max(static_cast<float>(i) / (kSize - 1), 1e-3f);
            const float r = clamp_roughness(static_cast<float>(j) / (kSize - 1)), alpha = r * r;
            const glm::vec3 n(0, 0, 1), v(std::sqrt(1.0f - n_dot_v * n_dot_v), 0.0f, n_dot_v);
            double a = 0, b = 0;
            for (uint32_t k = 0; k < kSamples; ++k) {
                const glm::vec2 xi((k + 0.5f) / kSamples, radical_inverse(k));
                const glm::vec3 h = sample_ggx(xi, alpha, n);
                const float v_dot_h = glm::dot(v, h);
                const glm::vec3 l = 2.0f * v_dot_h * h - v;
                if (l.z <= 0.0f || v_dot_h <= 0.0f) continue;
                // f (n.l) / pdf with pdf = D (n.h) / (4 v.h): D cancels.
                const float g = 4.0f * smith_visibility(n_dot_v, l.z, alpha) * l.z * v_dot_h / h.z;
                const float fc = std::pow(1.0f - v_dot_h, 5.0f);
                a += (1.0f - fc) * g;
                b += fc * g;
            }
            m_table[static_cast<size_t>(j) * kSize + i] = glm::vec2(a / kSamples, b / kSamples);
        }
}

glm::vec2 BrdfLut::lookup(float n_dot_v, float roughness) const {
    const float x = std::clamp(n_dot_v, 0.0f, 1.0f) * (kSize - 1);
    const float y = std::clamp(std::isfinite(roughness) ? roughness : 1.0f, 0.0f, 1.0f) * (kSize - 1);
    const int i0 = std::min(static_cast<int>(x), kSize - 2), j0 = std::min(static_cast<int>(y), kSize - 2);
    const float tx = x - i0, ty = y - j0;
    auto at = [&](int i, int j) { return m_table[static_cast<size_t>(j) * kSize + i]; };
    return glm::mix(glm::mix(at(i0, j0), at(i0 + 1, j0), tx),
                    glm::mix(at(i0, j0 + 1), at(i0 + 1, j0 + 1), tx), ty);
}

ImageBasedLight::ImageBasedLight(glm::vec3 radiance) : m_uniform(true), m_radiance(radiance) {
    // L00 of a constant: radiance * Y00 * 4 pi; the other bands are 0.
    m_sh[0] = radiance * (0.282095f * 4.0f * kPbrPi);
}

ImageBasedLight::ImageBasedLight(const EnvironmentMap& env, int threads) : m_env(&env) {
    constexpr int W = kWidth, H = kHeight, kSuper = 4;
    // The environment averaged over each texel of a latitude-longitude grid (4 x 4 lookups):
    // the source of both filters, coarse enough that 64 lobe samples do not alias.
    std::vector<glm::vec3> base(static_cast<size_t>(W) * H);
    parallel_chunks(H, 1, threads, [&](size_t first, size_t last) {
        for (size_t j = first; j < last; ++j)
            for (int i = 0; i < W; ++i) {
                glm::vec3 sum(0.0f);
                for (int sy = 0; sy < kSuper; ++sy)
                    for (int sx = 0; sx < kSuper; ++sx)
                        sum +=
                            env.lookup(latlong_direction((i + (sx + 0.5f) / kSuper) / W,
                                                         (static_cast<float>(j) + (sy + 0.5f) / kSuper) / H));
                base[j * W + i] = sum / static_cast<float>(kSuper * kSuper);
            }
    });
    // Spherical harmonics by the texels' solid angles (sin(theta) dtheta dphi), normalised
    // to 4 pi so that a constant projects exactly.
    double weight_sum = 0;
    std::array<glm::dvec3, 9> sh{};
    for (int j = 0; j < H; ++j) {
        const float v = (j + 0.5f) / H;
        const double w = std::sin(kPbrPi * v);
        for (int i = 0; i < W; ++i) {
            const glm::vec3 d = latlong_direction((i + 0.5f) / W, v);
            const auto y = sh_basis(d);
            for (int k = 0; k < 9; ++k)
                sh[k] += glm::dvec3(base[static_cast<size_t>(j) * W + i]) * (w * y[k]);
            weight_sum += w;
        }
    }
    for (int k = 0; k < 9; ++k) m_sh[k] = glm::vec3(sh[k] * (4.0 * kPbrPi / weight_sum));
    // GGX-prefiltered levels about r with n = v = r, weighted by n.l (Karis 2013).
    constexpr uint32_t kSamples = 64;
    m_levels.resize(kLevels - 1);
    for (int level = 1; level < kLevels; ++level) {
        const float r = clamp_roughness(static_cast<float>(level) / (kLevels - 1)), alpha = r * r;
        std::vector<glm::vec3>& map = m_levels[static_cast<size_t>(level - 1)];
        map.resize(static_cast<size_t>(W) * H);
        parallel_chunks(H, 1, threads, [&](size_t first, size_t last) {
            for (size_t j = first; j < last; ++j)
                for (int i = 0; i < W; ++i) {
                    const glm::vec3 n = latlong_direction((i + 0.5f) / W, (static_cast<float>(j) + 0.5f) / H);
                    glm::vec3 sum(0.0f);
                    float weight = 0.0f;
                    for (uint32_t k = 0; k < kSamples; ++k) {
                        const glm::vec3 h =
                            sample_ggx(glm::vec2((k + 0.5f) / kSamples, radical_inverse(k)), alpha, n);
                        const glm::vec3 l = 2.0f * glm::dot(n, h) * h - n;
                        const float n_dot_l = glm::dot(n, l);
                        if (n_dot_l <= 0.0f) continue;
                        sum += latlong_bilinear(base, W, H, l) * n_dot_l;
                        weight += n_dot_l;
                    }
                    map[j * W + i] = weight > 0.0f ? sum / weight : glm::vec3(0.0f);
                }
        });
    }
}

glm::vec3 ImageBasedLight::diffuse(glm::vec3 n) const {
    if (m_uniform) return m_radiance;
    // E(n) = sum A_l L_lm Y_lm(n) with A = (pi, 2pi/3, pi/4); divided by pi.
    const auto y = sh_basis(n);
    const float a[9] = {1.0f, 2.0f / 3, 2.0f / 3, 2.0f / 3, 0.25f, 0.25f, 0.25f, 0.25f, 0.25f};
    glm::vec3 e(0.0f);
    for (int k = 0; k < 9; ++k) e += m_sh[k] * (a[k] * y[k]);
    return glm::max(e, glm::vec3(0.0f));
}

glm::vec3 ImageBasedLight::level_lookup(int level, glm::vec3 r) const {
    if (level == 0) return m_env->lookup(r);
    return latlong_bilinear(m_levels[static_cast<size_t>(level - 1)], kWidth, kHeight, r);
}

glm::vec3 ImageBasedLight::specular(glm::vec3 r, float roughness) const {
    if (m_uniform) return m_radiance;
    const float t = std::clamp(std::isfinite(roughness) ? roughness : 1.0f, 0.0f, 1.0f) * (kLevels - 1);
    const int k0 = std::min(static_cast<int>(t), kLevels - 2);
    const float f = t - k0;
    if (f <= 0.0f) return level_lookup(k0, r);
    return glm::mix(level_lookup(k0, r), level_lookup(k0 + 1, r), f);
}

glm::vec3 pbr_ambient(const PbrSurface& s, glm::vec3 n, glm::vec3 v, const ImageBasedLight& ibl, float ao) {
    const float n_dot_v = std::max(glm::dot(n, v), 1e-4f);
    const float r = clamp_roughness(s.roughness);
    const glm::vec2 ab = BrdfLut::get().lookup(n_dot_v, r);
    const glm::vec3 f0 = s.f0();
    // Single scattering's share F0 A + B, and the energy it loses (1 - A - B) brought back
    // as multiply scattered light of average Fresnel F0 + (1 - F0) / 21.
    const glm::vec3 fss_ess = f0 * ab.x + ab.y;
    const float ems = std::clamp(1.0f - (ab.x + ab.y), 0.0f, 1.0f);
    const glm::vec3 f_avg = f0 + (glm::vec3(1.0f) - f0) / 21.0f;
    const glm::vec3 fms_ems = ems * fss_ess * f_avg / (glm::vec3(1.0f) - f_avg * ems);
    const glm::vec3 kd = s.diffuse_color() * glm::max(glm::vec3(1.0f) - fss_ess - fms_ems, glm::vec3(0.0f));
    const glm::vec3 reflected = glm::reflect(-v, n);
    const glm::vec3 irradiance = ibl.diffuse(n);
    return ao * (fss_ess * ibl.specular(reflected, s.roughness) + (fms_ems + kd) * irradiance);
}

}  // namespace texgraph
