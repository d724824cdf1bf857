#include "raster/shadow.hpp"

#include <algorithm>
#include <cmath>

#include "raster/camera.hpp"
#include "raster/raster.hpp"
#include "raster/render.hpp"

namespace texgraph {

ShadowMap::ShadowMap(const Mesh& mesh, glm::vec3 light_dir, const ShadowOptions& o, RenderScratch* scratch)
    : m_res(o.resolution),
      m_pcf(std::max(1, o.pcf | 1)),
      m_threads(o.threads),
      m_closed(o.closed),
      m_constant(o.constant_bias),
      m_slope(o.slope_bias) {
    update(mesh, light_dir, scratch);
}

void ShadowMap::update(const Mesh& mesh, glm::vec3 light_dir, RenderScratch* scratch) {
    glm::vec3 centre;
    float radius;
    mesh.bounds(centre, radius);
    const double r = std::max(1e-6, static_cast<double>(radius) * 1.01);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(light_dir));
    const glm::dvec3 c(centre);
    const glm::dmat4 view = view_matrix(c - dir * (2.0 * r), c);
    // Orthographic: x, y in [-r, r], eye depth 0 .. 4r onto NDC -1 .. 1.
    glm::dmat4 proj(1.0);
    proj[0][0] = 1.0 / r;
    proj[1][1] = 1.0 / r;
    proj[2][2] = -2.0 / (4.0 * r);
    proj[3][2] = -1.0;
    m_light = proj * view;
    // NDC to texels: sx = (x / 2 + 1/2) res, sy = (1/2 - y / 2) res; z stays (w is 1).
    glm::dmat4 to_texel(1.0);
    to_texel[0][0] = 0.5 * m_res;
    to_texel[1][1] = -0.5 * m_res;
    to_texel[3][0] = 0.5 * m_res;
    to_texel[3][1] = 0.5 * m_res;
    m_to_texel = glm::mat4(to_texel * m_light);
    m_plane = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(to_texel * m_light))));
    // A texel's world size, 2r / res, in light NDC z units (2 / 4r per world unit).
    m_bias_unit = static_cast<float>((2.0 * r / m_res) * (2.0 / (4.0 * r)));

    RenderScratch own;
    RenderScratch& scr = scratch ? *scratch : own;
    std::vector<glm::vec4>& clip = scr.clip;
    transform_vertices(mesh.positions, m_light, clip, m_threads);
    // The light is outside the map's sphere, which holds the mesh: a closed part's back
    // faces are behind its front faces from there, so the depth is the same without them.
    const int8_t* cull =
        m_closed && m_closed->side.size() == mesh.triangle_count() ? m_closed->side.data() : nullptr;
    setup_triangles(clip, mesh.indices, m_res, m_res, scr.triangles, scr.setup, m_threads, cull);
    // The depth is drawn into this map's own memory, lent to the raster buffer meanwhile.
    std::swap(scr.raster.depth, m_depth);
    rasterize(scr.triangles, m_res, m_res, scr.raster, m_threads, /*depth_only=*/true);
    std::swap(scr.raster.depth, m_depth);
}

float ShadowMap::lit(glm::vec3 p, glm::vec3 n) const {
    const glm::vec4 q = m_to_texel * glm::vec4(p, 1.0f);
    const float sx = q.x, sy = q.y;
    // n is a unit vector; either side: the plane is the same.
    // Far outside the map (or not a number): nothing there casts a shadow.
    if (!(sx > -1e9f && sx < 1e9f && sy > -1e9f && sy < 1e9f)) return 1.0f;
    // The receiver's plane: m.x dsx + m.y dsy + m.z dz = 0, so z changes by (gx, gy) per
    // texel. The light's projection is orthographic, so that slope is tan(theta) bias units
    // long (theta between n, either side, and the light): tan_t comes from it, capped at 10
    // (where cos(theta) < 0.0995), and the slope with it.
    const glm::vec3 m = m_plane * n;
    float gx = 0.0f, gy = 0.0f, tan_t = 10.0f;
    if (m.z != 0.0f) {
        const float inv = 1.0f / m.z;
        gx = -m.x * inv;
        gy = -m.y * inv;
        const float g2 = gx * gx + gy * gy, cap = 10.0f * m_bias_unit;
        if (g2 <= cap * cap) {
            tan_t = std::sqrt(g2) / m_bias_unit;
        } else {
            const float k = std::isfinite(g2) ? cap / std::sqrt(g2) : 0.0f;
            gx *= k;
            gy *= k;
        }
    }
    const float z = q.z - m_bias_unit * (m_constant + m_slope * tan_t);
    const int ci = static_cast<int>(std::floor(sx)), cj = static_cast<int>(std::floor(sy));
    const int h = m_pcf / 2;
    // z at the centre of texel (ci - h, j).
    auto row_start = [&](int j) {
        return z + gx * (static_cast<float>(ci - h) + 0.5f - sx) + gy * (static_cast<float>(j) + 0.5f - sy);
    };
    int lit_count = 0;
    if (ci - h >= 0 && cj - h >= 0 && ci + h < m_res && cj + h < m_res) {
        for (int j = cj - h; j <= cj + h; ++j) {
            const float* row = &m_depth[static_cast<size_t>(j) * m_res];
            float zt = row_start(j);
            for (int i = ci - h; i <= ci + h; ++i, zt += gx) lit_count += zt <= row[i];
        }
    } else {
        for (int j = cj - h; j <= cj + h; ++j) {
            float zt = row_start(j);
            for (int i = ci - h; i <= ci + h; ++i, zt += gx)
                // Outside the map nothing casts a shadow.
                lit_count += i < 0 || j < 0 || i >= m_res || j >= m_res || zt <= depth(i, j);
        }
    }
    return static_cast<float>(lit_count) / static_cast<float>(m_pcf * m_pcf);
}

}  // namespace texgraph
