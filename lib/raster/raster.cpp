#include "raster/raster.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "parallel/parallel.hpp"

namespace texgraph {

using parallel::parallel_chunks;

namespace {

constexpr int kSubpixelBits = 8;
constexpr int64_t kSubpixel = int64_t{1} << kSubpixelBits;
constexpr int kTile = kRasterTile;
constexpr size_t kMaxBinEntries = size_t{1} << 28;

struct ClipVertex {
    glm::dvec4 p;
    glm::dvec3 weights;
};

// Signed distance-like value of v to clip plane k (inside when >= 0): planes are
// w + x, w - x, w + y, w - y, w + z, w - z.
double plane_distance(const glm::dvec4& v, int k) {
    const double c = v[k >> 1];
    return (k & 1) ? v.w - c : v.w + c;
}

bool all_finite(const glm::dvec4& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.w);
}

// Bit k set: p is outside clip plane k.
unsigned outside_planes(const glm::dvec4& p) {
    unsigned mask = 0;
    for (int k = 0; k < 6; ++k)
        if (plane_distance(p, k) < 0.0) mask |= 1u << k;
    return mask;
}

bool less_lex(const glm::dvec4& a, const glm::dvec4& b) {
    for (int i = 0; i < 4; ++i)
        if (a[i] != b[i]) return a[i] < b[i];
    return false;
}

// The point where edge (a, b) crosses plane k. Computed from the lexicographically smaller
// end, so the two triangles sharing an edge get the same bits for the same crossing.
ClipVertex intersect(const ClipVertex& a0, const ClipVertex& b0, int k) {
    const bool swap = less_lex(b0.p, a0.p);
    const ClipVertex& a = swap ? b0 : a0;
    const ClipVertex& b = swap ? a0 : b0;
    const double da = plane_distance(a.p, k), db = plane_distance(b.p, k);
    const double t = da / (da - db);
    return {a.p + t * (b.p - a.p), a.weights + t * (b.weights - a.weights)};
}

// std::llround (half away from zero) without the library call, for |v| < 2^52: v - i is
// exact there.
int64_t round_half_away(double v) {
    const auto i = static_cast<int64_t>(v);
    const double f = v - static_cast<double>(i);
    return i + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0);
}

int64_t edge(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
    return (px - ax) * (by - ay) - (py - ay) * (bx - ax);
}

// The snapped screen position of clip-space point p in a width x height target: x to the
// right, y downward, in 1/256 pixel units.
void snap(const glm::dvec4& p, double iw, int width, int height, int64_t& x, int64_t& y) {
    const double sx = (p.x * iw * 0.5 + 0.5) * width;
    const double sy = (0.5 - p.y * iw * 0.5) * height;
    x = round_half_away(sx * kSubpixel);
    y = round_half_away(sy * kSubpixel);
}

// The signed area of t's snapped corners, or 0 where the triangle is degenerate or culled:
// with `cull` +1 it is dropped where the viewer sees its clockwise side, with -1 its
// counter-clockwise side.
int64_t visible_area(const RasterTriangle& t, int cull) {
    const int64_t area = edge(t.x[0], t.y[0], t.x[1], t.y[1], t.x[2], t.y[2]);
    // A positive area is counter-clockwise in NDC (y up): the side the viewer sees.
    if (cull != 0 && (area > 0) != (cull > 0)) return 0;
    return area;
}

// One winding for all: swaps two corners (with everything they carry) where the area is
// negative; then sets the area and the source.
void orient(RasterTriangle& t, int64_t area, uint32_t source) {
    if (area < 0) {
        std::swap(t.x[1], t.x[2]);
        std::swap(t.y[1], t.y[2]);
        std::swap(t.z[1], t.z[2]);
        std::swap(t.inv_w[1], t.inv_w[2]);
        std::swap(t.weights[1], t.weights[2]);
        area = -area;
    }
    t.area2 = area;
    t.source = source;
}

void emit(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c, uint32_t source, int width,
          int height, int cull, std::vector<RasterTriangle>& out) {
    RasterTriangle t;
    const ClipVertex* v[3] = {&a, &b, &c};
    double iw[3];
    for (int k = 0; k < 3; ++k) {
        const double w = v[k]->p.w;
        if (!(w > 0.0)) return;
        iw[k] = 1.0 / w;
        snap(v[k]->p, iw[k], width, height, t.x[k], t.y[k]);
    }
    const int64_t area = visible_area(t, cull);
    if (area == 0) return;
    for (int k = 0; k < 3; ++k) {
        t.z[k] = static_cast<float>(v[k]->p.z * iw[k]);
        t.inv_w[k] = static_cast<float>(iw[k]);
        t.weights[k] = glm::vec3(v[k]->weights);
    }
    orient(t, area, source);
    out.push_back(t);
}

// emit() of a triangle inside the view volume from its projected vertices: the same bits.
void emit_snapped(const SnappedVertex& a, const SnappedVertex& b, const SnappedVertex& c, uint32_t source,
                  int cull, std::vector<RasterTriangle>& out) {
    RasterTriangle t;
    const SnappedVertex* v[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) t.x[k] = v[k]->x, t.y[k] = v[k]->y;
    const int64_t area = visible_area(t, cull);
    if (area == 0) return;
    for (int k = 0; k < 3; ++k) {
        t.z[k] = v[k]->z, t.inv_w[k] = v[k]->inv_w;
        t.weights[k] = glm::vec3(0.0f);
        t.weights[k][k] = 1.0f;
    }
    orient(t, area, source);
    out.push_back(t);
}

// Draws the binned triangles [first, last) of the tile whose inclusive pixel bounds are
// (tx0, ty0) .. (tx1, ty1), in order.
template <bool kDepthOnly>
void scan_tile(const std::vector<RasterTriangle>& tris, const std::vector<RasterBuffer::Range>& ranges,
               const uint32_t* first, const uint32_t* last, int tx0, int ty0, int tx1, int ty1, int width,
               RasterBuffer& buf) {
    float* const depth = buf.depth.data();
    uint32_t* const triangle = buf.triangle.data();
    for (const uint32_t* b = first; b != last; ++b) {
        const uint32_t id = *b;
        const RasterTriangle& t = tris[id];
        const RasterBuffer::Range& r = ranges[id];
        const int x0 = std::max(r.x0, tx0), x1 = std::min(r.x1, tx1);
        const int y0 = std::max(r.y0, ty0), y1 = std::min(r.y1, ty1);
        if (x0 > x1 || y0 > y1) continue;
        // Edge k is the one opposite corner k, from corner k+1 to corner k+2. The bias makes
        // "E == 0" fail on edges that are neither top nor left. Along a row E_k grows by
        // step_x[k] per pixel; down a column it shrinks by step_y[k].
        int64_t e_row[3], step_x[3], step_y[3], bias[3];
        const int64_t px = int64_t{x0} * kSubpixel + kSubpixel / 2,
                      py = int64_t{y0} * kSubpixel + kSubpixel / 2;
        for (int k = 0; k < 3; ++k) {
            const int a = (k + 1) % 3, c = (k + 2) % 3;
            const int64_t dx = t.x[c] - t.x[a], dy = t.y[c] - t.y[a];
            const bool top_left = dy > 0 || (dy == 0 && dx < 0);
            bias[k] = top_left ? 0 : -1;
            e_row[k] = edge(t.x[a], t.y[a], t.x[c], t.y[c], px, py) + bias[k];
            step_x[k] = kSubpixel * dy;
            step_y[k] = kSubpixel * dx;
        }
        // Depth from the exact (unbiased) edge values: z = z2 + (z0 - z2) a0 + (z1 - z2) a1
        // with a_k = E_k / area. The edge values are integers below 2^53, so their doubles
        // step exactly.
        const double inv_area = 1.0 / static_cast<double>(t.area2);
        const double cz0 = (static_cast<double>(t.z[0]) - t.z[2]) * inv_area;
        const double cz1 = (static_cast<double>(t.z[1]) - t.z[2]) * inv_area;
        const double z2 = t.z[2];
        const double fx0 = static_cast<double>(step_x[0]), fx1 = static_cast<double>(step_x[1]);
        double f_row0 = static_cast<double>(e_row[0] - bias[0]),
               f_row1 = static_cast<double>(e_row[1] - bias[1]);
        for (int y = y0; y <= y1; ++y) {
            int64_t e0 = e_row[0], e1 = e_row[1], e2 = e_row[2];
            double f0 = f_row0, f1 = f_row1;
            float* drow = depth + static_cast<size_t>(y) * width;
            bool entered = false;
            for (int x = x0; x <= x1; ++x) {
                if ((e0 | e1 | e2) >= 0) {
                    entered = true;
                    const float z = static_cast<float>(z2 + cz0 * f0 + cz1 * f1);
                    if (z < drow[x]) {
                        drow[x] = z;
                        if constexpr (!kDepthOnly) triangle[static_cast<size_t>(y) * width + x] = id;
                    }
                } else if (entered) {
                    break;  // a triangle is convex: its row ends here
                }
                e0 += step_x[0], e1 += step_x[1], e2 += step_x[2];
                f0 += fx0, f1 += fx1;
            }
            e_row[0] -= step_y[0], e_row[1] -= step_y[1], e_row[2] -= step_y[2];
            f_row0 -= static_cast<double>(step_y[0]), f_row1 -= static_cast<double>(step_y[1]);
        }
    }
}

}  // namespace

void transform_vertices(const std::vector<glm::vec3>& positions, const glm::dmat4& to_clip,
                        std::vector<glm::vec4>& clip, int threads) {
    clip.resize(positions.size());
    parallel_chunks(clip.size(), 16384, threads, [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i)
            clip[i] = glm::vec4(to_clip * glm::dvec4(glm::dvec3(positions[i]), 1.0));
    });
}

void clip_and_setup(const glm::vec4& p0, const glm::vec4& p1, const glm::vec4& p2, uint32_t source, int width,
                    int height, std::vector<RasterTriangle>& out, int cull) {
    std::array<ClipVertex, 3> tri = {ClipVertex{glm::dvec4(p0), {1, 0, 0}},
                                     ClipVertex{glm::dvec4(p1), {0, 1, 0}},
                                     ClipVertex{glm::dvec4(p2), {0, 0, 1}}};
    unsigned outside_any = 0, outside_all = 0x3f;
    for (const auto& v : tri) {
        if (!all_finite(v.p)) return;
        const unsigned mask = outside_planes(v.p);
        outside_any |= mask;
        outside_all &= mask;
    }
    if (outside_all) return;  // wholly outside one plane
    if (!outside_any) {
        emit(tri[0], tri[1], tri[2], source, width, height, cull, out);
        return;
    }
    // Sutherland-Hodgman against each plane the triangle crosses: at most 9 vertices.
    std::array<ClipVertex, 12> poly_a, poly_b;
    size_t n = 3;
    std::copy(tri.begin(), tri.end(), poly_a.begin());
    ClipVertex* cur = poly_a.data();
    ClipVertex* next = poly_b.data();
    for (int k = 0; k < 6 && n >= 3; ++k) {
        if (!(outside_any & (1u << k))) continue;
        size_t m = 0;
        for (size_t i = 0; i < n; ++i) {
            const ClipVertex& a = cur[i];
            const ClipVertex& b = cur[(i + 1) % n];
            const double da = plane_distance(a.p, k), db = plane_distance(b.p, k);
            if (da >= 0.0) next[m++] = a;
            if ((da >= 0.0) != (db >= 0.0)) next[m++] = intersect(a, b, k);
        }
        std::swap(cur, next);
        n = m;
    }
    for (size_t i = 1; i + 1 < n; ++i) emit(cur[0], cur[i], cur[i + 1], source, width, height, cull, out);
}

std::vector<RasterTriangle> setup_triangles(const std::vector<glm::vec4>& clip,
                                            const std::vector<uint32_t>& indices, int width, int height,
                                            int threads, const int8_t* cull) {
    std::vector<RasterTriangle> out;
    SetupScratch scratch;
    setup_triangles(clip, indices, width, height, out, scratch, threads, cull);
    return out;
}

void setup_triangles(const std::vector<glm::vec4>& clip, const std::vector<uint32_t>& indices, int width,
                     int height, std::vector<RasterTriangle>& out, SetupScratch& scratch, int threads,
                     const int8_t* cull) {
    // Each vertex projected once, as emit() projects a corner.
    std::vector<SnappedVertex>& snapped = scratch.vertices;
    snapped.resize(clip.size());
    parallel_chunks(clip.size(), 16384, threads, [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) {
            const glm::dvec4 p(clip[i]);
            SnappedVertex& s = snapped[i];
            s.usable = all_finite(p) && p.w > 0.0;
            s.outside = static_cast<uint8_t>(outside_planes(p));
            if (!s.usable) continue;
            const double iw = 1.0 / p.w;
            snap(p, iw, width, height, s.x, s.y);
            s.z = static_cast<float>(p.z * iw);
            s.inv_w = static_cast<float>(iw);
        }
    });
    const size_t ntri = indices.size() / 3;
    constexpr size_t kGrain = 8192;
    const size_t chunks = (ntri + kGrain - 1) / kGrain;
    std::vector<std::vector<RasterTriangle>>& parts = scratch.parts;
    parts.resize(chunks);
    parallel_chunks(ntri, kGrain, threads, [&](size_t first, size_t last) {
        auto& part = parts[first / kGrain];
        part.clear();
        part.reserve(last - first);
        for (size_t t = first; t < last; ++t) {
            const uint32_t* v = &indices[3 * t];
            const SnappedVertex &a = snapped[v[0]], &b = snapped[v[1]], &c = snapped[v[2]];
            const int side = cull ? cull[t] : 0;
            // Finite, w > 0 and inside every plane: clip_and_setup would emit it unclipped.
            if ((a.outside | b.outside | c.outside) == 0 && a.usable && b.usable && c.usable)
                emit_snapped(a, b, c, static_cast<uint32_t>(t), side, part);
            else
                clip_and_setup(clip[v[0]], clip[v[1]], clip[v[2]], static_cast<uint32_t>(t), width, height,
                               part, side);
        }
    });
    // The pieces in chunk order (so in source order), copied in parallel.
    std::vector<size_t> offset(chunks + 1, 0);
    for (size_t c = 0; c < chunks; ++c) offset[c + 1] = offset[c] + parts[c].size();
    out.resize(offset[chunks]);
    parallel_chunks(chunks, 1, threads, [&](size_t first, size_t last) {
        for (size_t c = first; c < last; ++c)
            std::copy(parts[c].begin(), parts[c].end(), out.begin() + static_cast<long>(offset[c]));
    });
}

RasterBuffer rasterize(const std::vector<RasterTriangle>& tris, int width, int height, int threads) {
    RasterBuffer buf;
    rasterize(tris, width, height, buf, threads);
    return buf;
}

void rasterize(const std::vector<RasterTriangle>& tris, int width, int height, RasterBuffer& buf, int threads,
               bool depth_only, const TileDone* on_tile) {
    buf.width = width;
    buf.height = height;
    const size_t npix = static_cast<size_t>(width) * height;
    const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
    const size_t ntiles = static_cast<size_t>(tiles_x) * tiles_y;
    // Clearing the buffers is part of the tile pass (each tile clears its own rows), so the
    // pages are touched by the thread that draws them and a reused buffer is not cleared
    // twice.
    buf.depth.resize(npix);
    if (depth_only)
        buf.triangle.clear();
    else
        buf.triangle.resize(npix);

    // Binning, so each tile sees its triangles in input order. Pixel range of a triangle:
    // the centres i * 256 + 128 inside its snapped bounding box. In parallel over up to
    // kBinChunks runs of triangles: each run counts its triangles per tile, the counts are
    // laid out tile by tile and run by run (so each tile's list is in input order), and each
    // run fills its own slots. The bins do not depend on the thread count.
    using Range = RasterBuffer::Range;
    auto range_of = [&](const RasterTriangle& t) {
        const int64_t xmin = std::min({t.x[0], t.x[1], t.x[2]}), xmax = std::max({t.x[0], t.x[1], t.x[2]});
        const int64_t ymin = std::min({t.y[0], t.y[1], t.y[2]}), ymax = std::max({t.y[0], t.y[1], t.y[2]});
        auto lo = [](int64_t v) {
            return static_cast<int>((v - kSubpixel / 2 + kSubpixel - 1) >> kSubpixelBits);
        };
        auto hi = [](int64_t v) { return static_cast<int>((v - kSubpixel / 2) >> kSubpixelBits); };
        Range r{std::max(lo(xmin), 0), std::min(hi(xmax), width - 1), std::max(lo(ymin), 0),
                std::min(hi(ymax), height - 1)};
        return r;
    };
    constexpr size_t kBinChunks = 64;
    const size_t ntri = tris.size();
    const size_t run = std::max<size_t>(4096, (ntri + kBinChunks - 1) / kBinChunks);
    const size_t runs = (ntri + run - 1) / run;
    std::vector<Range>& ranges = buf.ranges;
    ranges.resize(ntri);
    std::vector<uint32_t>& slot = buf.slots;  // per run and tile: count, then next slot
    slot.assign(runs * ntiles, 0);
    parallel_chunks(ntri, run, threads, [&](size_t first, size_t last) {
        uint32_t* count = &slot[first / run * ntiles];
        for (size_t i = first; i < last; ++i) {
            ranges[i] = range_of(tris[i]);
            const Range& r = ranges[i];
            if (r.x0 > r.x1 || r.y0 > r.y1) continue;
            for (int ty = r.y0 / kTile; ty <= r.y1 / kTile; ++ty)
                for (int tx = r.x0 / kTile; tx <= r.x1 / kTile; ++tx)
                    ++count[static_cast<size_t>(ty) * tiles_x + tx];
        }
    });
    std::vector<size_t>& counts = buf.bin_starts;  // tile t's bins are [counts[t], counts[t + 1])
    counts.resize(ntiles + 1);
    size_t total = 0;
    for (size_t tile = 0; tile < ntiles; ++tile) {
        counts[tile] = total;
        for (size_t c = 0; c < runs; ++c) {
            const size_t n = slot[c * ntiles + tile];
            // Huge triangles over a huge target: bound the bins (4 bytes per triangle and tile).
            if (total + n > kMaxBinEntries)
                throw std::length_error(
                    "rasterize: more than the " + std::to_string(kMaxBinEntries) +
                    " triangle-tile overlaps a frame may have (use a smaller size or fewer "
                    "large triangles)");
            slot[c * ntiles + tile] = static_cast<uint32_t>(total);
            total += n;
        }
    }
    counts[ntiles] = total;
    std::vector<uint32_t>& bins = buf.bins;
    bins.resize(total);
    parallel_chunks(ntri, run, threads, [&](size_t first, size_t last) {
        uint32_t* next = &slot[first / run * ntiles];
        for (size_t i = first; i < last; ++i) {
            const Range& r = ranges[i];
            if (r.x0 > r.x1 || r.y0 > r.y1) continue;
            for (int ty = r.y0 / kTile; ty <= r.y1 / kTile; ++ty)
                for (int tx = r.x0 / kTile; tx <= r.x1 / kTile; ++tx)
                    bins[next[static_cast<size_t>(ty) * tiles_x + tx]++] = static_cast<uint32_t>(i);
        }
    });

    parallel_chunks(ntiles, 1, threads, [&](size_t first, size_t last) {
        for (size_t tile = first; tile < last; ++tile) {
            const int tx0 = static_cast<int>(tile % tiles_x) * kTile,
                      ty0 = static_cast<int>(tile / tiles_x) * kTile;
            const int tx1 = std::min(tx0 + kTile, width) - 1, ty1 = std::min(ty0 + kTile, height) - 1;
            for (int y = ty0; y <= ty1; ++y) {
                const size_t row = static_cast<size_t>(y) * width;
                std::fill(buf.depth.begin() + static_cast<long>(row + tx0),
                          buf.depth.begin() + static_cast<long>(row + tx1 + 1),
                          std::numeric_limits<float>::infinity());
                if (!depth_only)
                    std::fill(buf.triangle.begin() + static_cast<long>(row + tx0),
                              buf.triangle.begin() + static_cast<long>(row + tx1 + 1), kNoTriangle);
            }
            const uint32_t* first = bins.data() + counts[tile];
            const uint32_t* last = bins.data() + counts[tile + 1];
            if (depth_only)
                scan_tile<true>(tris, ranges, first, last, tx0, ty0, tx1, ty1, width, buf);
            else
                scan_tile<false>(tris, ranges, first, last, tx0, ty0, tx1, ty1, width, buf);
            if (on_tile) (*on_tile)(tx0, ty0, tx1 + 1, ty1 + 1);
        }
    });
}

glm::dvec3 screen_barycentrics(const RasterTriangle& t, double px, double py) {
    const double x = px * kSubpixel, y = py * kSubpixel;
    auto e = [&](int a, int c) {
        return (x - static_cast<double>(t.x[a])) * static_cast<double>(t.y[c] - t.y[a]) -
               (y - static_cast<double>(t.y[a])) * static_cast<double>(t.x[c] - t.x[a]);
    };
    const double inv = 1.0 / static_cast<double>(t.area2);
    const double a0 = e(1, 2) * inv, a1 = e(2, 0) * inv;
    return {a0, a1, 1.0 - a0 - a1};
}

SourcePlanes::SourcePlanes(const RasterTriangle& t, bool perspective) {
    rx = static_cast<double>(t.x[0]) / kSubpixel;
    ry = static_cast<double>(t.y[0]) / kSubpixel;
    // Screen barycentric a_k = E_k / area: 1, 0, 0 at corner 0, and E_k's slopes per pixel.
    const double inv = 1.0 / static_cast<double>(t.area2);
    n0 = nx = ny = glm::dvec3(0.0);
    d0 = ddx = ddy = 0.0;
    for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, c = (k + 2) % 3;
        const double gx = static_cast<double>(kSubpixel * (t.y[c] - t.y[a])) * inv;
        const double gy = -static_cast<double>(kSubpixel * (t.x[c] - t.x[a])) * inv;
        const double iw = perspective ? static_cast<double>(t.inv_w[k]) : 1.0;
        const glm::dvec3 wk(t.weights[k]);
        if (k == 0) {
            n0 = iw * wk;
            d0 = iw;
        }
        nx += (iw * gx) * wk;
        ny += (iw * gy) * wk;
        ddx += iw * gx;
        ddy += iw * gy;
    }
}

glm::vec3 source_barycentrics(const RasterTriangle& t, double px, double py, bool perspective) {
    return SourcePlanes(t, perspective).at(px, py);
}

}  // namespace texgraph
