#include "raster/shadow.hpp"

#include <algorithm>
#include <cmath>

#include "raster/camera.hpp"
#include "raster/raster.hpp"

namespace texgraph {

ShadowMap::ShadowMap(const Mesh& mesh, glm::vec3 light_dir, const ShadowOptions& o)
    : m_res(o.resolution), m_pcf(std::max(1, o.pcf | 1)), m_constant(o.constant_bias), m_slope(o.slope_bias) {
    glm::vec3 centre;
    float radius;
    mesh.bounds(centre, radius);
    const double r = std::max(1e-6, static_cast<double>(radius) * 1.01);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(light_dir));
    m_to_light = glm::vec3(-dir);
    const glm::dvec3 c(centre);
    const glm::dmat4 view = view_matrix(c - dir * (2.0 * r), c);
    // Orthographic: x, y in [-r, r], eye depth 0 .. 4r onto NDC -1 .. 1.
    glm::dmat4 proj(1.0);
    proj[0][0] = 1.0 / r;
    proj[1][1] = 1.0 / r;
    proj[2][2] = -2.0 / (4.0 * r);
    proj[3][2] = -1.0;
    m_light = proj * view;
    m_texel_world = 2.0 * r / m_res;
    m_ndc_per_world = 2.0 / (4.0 * r);

    std::vector<glm::vec4> clip(mesh.positions.size());
    parallel_chunks(clip.size(), 16384, o.threads, [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i)
            clip[i] = glm::vec4(m_light * glm::dvec4(glm::dvec3(mesh.positions[i]), 1.0));
    });
    const auto tris = setup_triangles(clip, mesh.indices, m_res, m_res, o.threads);
    RasterBuffer buf;
    rasterize(tris, m_res, m_res, buf, o.threads, /*depth_only=*/true);
    m_depth = std::move(buf.depth);
}

float ShadowMap::lit(glm::vec3 p, glm::vec3 n) const {
    const glm::dvec4 q = m_light * glm::dvec4(glm::dvec3(p), 1.0);
    const double sx = (q.x * 0.5 + 0.5) * m_res, sy = (0.5 - q.y * 0.5) * m_res;
    const float cos_t = std::clamp(glm::dot(glm::normalize(n), m_to_light), 0.0f, 1.0f);
    const float tan_t = cos_t > 0.0995f ? std::sqrt(1.0f - cos_t * cos_t) / cos_t : 10.0f;
    const double bias = m_texel_world * (m_constant + m_slope * tan_t) * m_ndc_per_world;
    const double z = q.z - bias;
    if (!std::isfinite(sx) || !std::isfinite(sy)) return 1.0f;
    const int ci = static_cast<int>(std::floor(sx)), cj = static_cast<int>(std::floor(sy));
    const int h = m_pcf / 2;
    int lit_count = 0, total = 0;
    for (int dj = -h; dj <= h; ++dj)
        for (int di = -h; di <= h; ++di) {
            const int i = ci + di, j = cj + dj;
            ++total;
            // Outside the map nothing casts a shadow.
            if (i < 0 || j < 0 || i >= m_res || j >= m_res || z <= depth(i, j)) ++lit_count;
        }
    return static_cast<float>(lit_count) / static_cast<float>(total);
}

}  // namespace texgraph
