#pragma once
// The arithmetic of the surface nodes (surface.cpp), shared by their two modes: `procedural`
// evaluates the height again at each moved point (a block of points at a time), `raster`
// reads the moved points from the height baked once into a buffer (surface_raster.cpp, a
// row of texels at a time). Each kernel takes `at(dx, dy)`, the height at every point moved
// by (dx, dy) in domain units, returning an object whose plane(0) holds its n values and
// stays valid while the object lives; the same samples give the same bits in both modes.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>

#include "graph/node_type.hpp"

namespace texgraph::surface {

/// Which surface node.
enum class Kind { Normal, Curvature, Occlusion };

/// The gradient (dh/du, dh/dv) by central differences or the Sobel operator at step d.
template <class At>
void gradient(At&& at, size_t n, float d, bool sobel, float* gu, float* gv) {
    if (!sobel) {
        const auto e = at(d, 0.0f), w = at(-d, 0.0f);
        const auto s = at(0.0f, d), nn = at(0.0f, -d);
        const float inv = 1.0f / (2.0f * d);
        for (size_t i = 0; i < n; ++i) {
            gu[i] = (e.plane(0)[i] - w.plane(0)[i]) * inv;
            gv[i] = (s.plane(0)[i] - nn.plane(0)[i]) * inv;
        }
        return;
    }
    // Sobel: the central difference along one axis, smoothed (1, 2, 1) along the other.
    std::fill_n(gu, n, 0.0f);
    std::fill_n(gv, n, 0.0f);
    static constexpr int kOffsets[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0},
                                           {1, 0},   {-1, 1}, {0, 1},  {1, 1}};
    for (const auto& o : kOffsets) {
        const auto h = at(static_cast<float>(o[0]) * d, static_cast<float>(o[1]) * d);
        const float wu = static_cast<float>(o[0] * (o[1] == 0 ? 2 : 1));
        const float wv = static_cast<float>(o[1] * (o[0] == 0 ? 2 : 1));
        const float* p = h.plane(0);
        for (size_t i = 0; i < n; ++i) {
            gu[i] += wu * p[i];
            gv[i] += wv * p[i];
        }
    }
    const float inv = 1.0f / (8.0f * d);
    for (size_t i = 0; i < n; ++i) {
        gu[i] *= inv;
        gv[i] *= inv;
    }
}

/// normal_from_height's settings.
struct NormalSettings {
    explicit NormalSettings(const NodeArgs& a)
        : strength(static_cast<float>(a.number("strength"))),
          distance(static_cast<float>(a.number("distance"))),
          sobel(a.choice("method") == "sobel"),
          y_sign(a.choice("convention") == "opengl" ? 1.0f : -1.0f) {}
    float strength;
    float distance;
    bool sobel;
    float y_sign;  // +1: OpenGL (green up), -1: DirectX (green down)

    /// The slopes of the scaled height in the normal map's x and y (y up for OpenGL) at step
    /// d: the normal is normalize(-sx, -sy, 1).
    template <class At>
    void slopes(At&& at, size_t n, float d, float* sx, float* sy) const {
        gradient(at, n, d, sobel, sx, sy);
        // v runs down the image: a height rising with v slopes down in OpenGL's y.
        for (size_t i = 0; i < n; ++i) {
            sx[i] *= strength;
            sy[i] *= -y_sign * strength;
        }
    }
};

/// Writes normalize(-sx, -sy, 1) encoded as 0.5 n + 0.5 into r, g, b.
inline void encode_normal(const float* sx, const float* sy, size_t n, float* r, float* g, float* b) {
    for (size_t i = 0; i < n; ++i) {
        const float inv = 1.0f / std::sqrt(sx[i] * sx[i] + sy[i] * sy[i] + 1.0f);
        r[i] = 0.5f - 0.5f * sx[i] * inv;
        g[i] = 0.5f - 0.5f * sy[i] * inv;
        b[i] = 0.5f + 0.5f * inv;
    }
}

/// curvature: 0.5 + 0.5 tanh(-strength * laplacian) at step d, from the five samples.
template <class At>
void curvature(At&& at, size_t n, float d, float strength, float* o) {
    const auto c = at(0.0f, 0.0f);
    const auto e = at(d, 0.0f), w = at(-d, 0.0f);
    const auto s = at(0.0f, d), nn = at(0.0f, -d);
    const float k = strength / (d * d);
    for (size_t i = 0; i < n; ++i) {
        // Differences first: the four neighbours minus the centre, each small.
        const float h = c.plane(0)[i];
        const float lap =
            ((e.plane(0)[i] - h) + (w.plane(0)[i] - h)) + ((s.plane(0)[i] - h) + (nn.plane(0)[i] - h));
        o[i] = 0.5f - 0.5f * std::tanh(k * lap);
    }
}

/// ambient_occlusion's settings and kernel (horizon-based; see its description).
struct OcclusionSettings {
    explicit OcclusionSettings(const NodeArgs& a)
        : strength(static_cast<float>(a.number("strength"))),
          radius(static_cast<float>(a.number("radius"))),
          directions(a.integer("directions")),
          samples(a.integer("samples")) {}
    float strength;
    float radius;
    int directions;
    int samples;

    /// o: the result; bp, bn, m: scratch of n floats each.
    template <class At>
    void run(At&& at, size_t n, float* o, float* bp, float* bn, float* m) const {
        const auto centre = at(0.0f, 0.0f);
        const float* h0 = centre.plane(0);
        std::fill_n(o, n, 0.0f);
        const float t1 = radius / static_cast<float>(samples);
        for (int k = 0; k < directions; ++k) {
            const double phi = M_PI * k / directions;
            const float cx = static_cast<float>(std::cos(phi)), cy = static_cast<float>(std::sin(phi));
            std::fill_n(bp, n, 0.0f);
            std::fill_n(bn, n, 0.0f);
            for (int s = 1; s <= samples; ++s) {
                const float t = radius * static_cast<float>(s) / static_cast<float>(samples);
                const auto hp = at(cx * t, cy * t);
                const auto hn = at(-cx * t, -cy * t);
                const float *p = hp.plane(0), *q = hn.plane(0);
                if (s == 1)  // the tangent line's slope, from the nearest samples
                    for (size_t i = 0; i < n; ++i) m[i] = strength * (p[i] - q[i]) / (2.0f * t1);
                for (size_t i = 0; i < n; ++i) {
                    // Heights above the tangent line at distance t on each side.
                    const float ep = strength * (p[i] - h0[i]) - m[i] * t;
                    const float en = strength * (q[i] - h0[i]) + m[i] * t;
                    bp[i] = std::max(bp[i], sin2(ep, t));
                    bn[i] = std::max(bn[i], sin2(en, t));
                }
            }
            for (size_t i = 0; i < n; ++i) o[i] += bp[i] + bn[i];
        }
        const float inv = 1.0f / static_cast<float>(2 * directions);
        for (size_t i = 0; i < n; ++i) o[i] = 1.0f - o[i] * inv;
    }

    /// sin^2 of the elevation of a point e above the line at distance t; 0 below it.
    static float sin2(float e, float t) { return e > 0.0f ? e * e / (e * e + t * t) : 0.0f; }
};

/// The raster mode of a surface node (surface_raster.cpp): a RasterNode over the height.
std::unique_ptr<NodeImpl> make_raster(const NodeArgs& a, Kind kind);

}  // namespace texgraph::surface
