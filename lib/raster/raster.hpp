#pragma once
// The rasterizer core: clipping in homogeneous space, triangle setup, a tile-parallel
// scan conversion with a top-left fill rule and a depth buffer.
//
// Common principles:
// - Clip space is OpenGL's: a point is inside the view volume when -w <= x, y, z <= w.
//   Every triangle is clipped against the six planes in homogeneous space (before the
//   divide), so a triangle crossing the near plane is cut there: it neither disappears nor
//   explodes through w = 0.
// - Screen space: x to the right, y downward, row 0 at the top; pixel (i, j) covers
//   [i, i + 1) x [j, j + 1) and is sampled at its centre (i + 1/2, j + 1/2). NDC y = +1 is
//   the top row. Vertex positions are snapped to 1/256 of a pixel and the edge functions
//   are evaluated exactly in 64-bit integers.
// - Fill rule: a pixel centre exactly on an edge belongs to the triangle only when the edge
//   is a top edge (horizontal, the triangle below it) or a left edge, so two triangles
//   sharing an edge draw each pixel on it exactly once, and a mesh without holes covers
//   each pixel once.
// - Depth test: smaller NDC depth wins; on equal depth the triangle earlier in the input
//   wins. Each tile handles its triangles in input order, so the result is bit-identical
//   for any thread count.
// - No face culling by default: both sides of a triangle are drawn. Callers may drop the
//   back faces of closed parts of a mesh (ClosedParts), which no eye outside them sees.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

namespace texgraph {

/// Raster targets are bounded so that the fixed-point edge functions cannot overflow and
/// a frame fits in memory: each side at most kMaxRasterSide pixels.
inline constexpr int kMaxRasterSide = 16384;
inline constexpr uint32_t kNoTriangle = 0xffffffffu;
/// The side of the square tiles the scan conversion draws in parallel (and hands to TileDone).
inline constexpr int kRasterTile = 64;

/// A triangle after clipping and setup, ready to scan. `weights[k]` are the barycentric
/// coordinates of corner k in the source triangle (the identity for an unclipped one), so
/// any source attribute can be interpolated from them.
struct RasterTriangle {
    int64_t x[3], y[3];    // snapped screen position, 1/256 pixel units
    float z[3];            // NDC depth z / w
    float inv_w[3];        // 1 / w
    glm::vec3 weights[3];  // corner k in source barycentrics
    uint32_t source = 0;   // index of the source triangle
    int64_t area2 = 0;     // twice the area in fixed units squared (> 0)
};

/// Clips triangle (p0, p1, p2) given in clip space against the view volume and appends the
/// resulting triangles (0 to 7) to `out`, snapped for a width x height target; degenerate
/// ones (zero area after snapping) are dropped. With `cull` +1 the triangle is dropped
/// where the viewer sees its clockwise side (in NDC, y up), with -1 where it sees the
/// counter-clockwise side, with 0 never (ClosedParts::side: the back faces of closed parts).
void clip_and_setup(const glm::vec4& p0, const glm::vec4& p1, const glm::vec4& p2, uint32_t source, int width,
                    int height, std::vector<RasterTriangle>& out, int cull = 0);

/// The vertex stage: clip[i] = to_clip * (positions[i], 1), in double precision, in parallel
/// (`clip` is resized and its memory reused).
void transform_vertices(const std::vector<glm::vec3>& positions, const glm::dmat4& to_clip,
                        std::vector<glm::vec4>& clip, int threads = 0);

/// Every triangle of an indexed mesh whose vertices are already in clip space, in source
/// order (parallel over chunks; the order and the bits do not depend on the thread count).
/// `cull` (optional) holds clip_and_setup's `cull` for each triangle.
std::vector<RasterTriangle> setup_triangles(const std::vector<glm::vec4>& clip,
                                            const std::vector<uint32_t>& indices, int width, int height,
                                            int threads = 0, const int8_t* cull = nullptr);
/// A vertex projected once for all the triangles that share it: its snapped screen position,
/// depth and 1/w as clip_and_setup computes them for a triangle inside the view volume.
struct SnappedVertex {
    int64_t x = 0, y = 0;
    float z = 0.0f, inv_w = 0.0f;
    uint8_t outside = 0;  // bit k: outside clip plane k
    bool usable = false;  // finite, and w > 0
};
/// setup_triangles' working memory, kept between frames by the caller.
struct SetupScratch {
    std::vector<std::vector<RasterTriangle>> parts;  // one list per chunk of triangles
    std::vector<SnappedVertex> vertices;
};
/// The same into `out`, reusing its memory and that of `scratch`. The vertices are projected
/// once each; a triangle inside the view volume is set up from them (the same bits as
/// clip_and_setup), any other goes through clip_and_setup.
void setup_triangles(const std::vector<glm::vec4>& clip, const std::vector<uint32_t>& indices, int width,
                     int height, std::vector<RasterTriangle>& out, SetupScratch& scratch, int threads = 0,
                     const int8_t* cull = nullptr);

/// What a raster pass leaves: per pixel the NDC depth (+inf where nothing was drawn) and
/// the index into the RasterTriangle list of the triangle seen there (kNoTriangle where
/// nothing was drawn).
struct RasterBuffer {
    int width = 0, height = 0;
    std::vector<float> depth;
    std::vector<uint32_t> triangle;

    // The binning's working memory, kept so that the next frame reuses it.
    struct Range {
        int x0, x1, y0, y1;  // inclusive pixels of a triangle's bounding box
    };
    std::vector<Range> ranges;
    std::vector<uint32_t> slots, bins;
    std::vector<size_t> bin_starts;
};

/// Scan-converts `tris` into a new buffer, parallel over 64 x 64 tiles (the binning of
/// triangles to tiles too).
RasterBuffer rasterize(const std::vector<RasterTriangle>& tris, int width, int height, int threads = 0);
/// Called by rasterize() for each tile as soon as its pixels are final, on the thread that drew
/// it, with the tile's pixel bounds [x0, x1) x [y0, y1) (tiles are kRasterTile pixels square
/// from the top-left corner, the last ones in a row or column cut at the target's edge).
using TileDone = std::function<void(int x0, int y0, int x1, int y1)>;
/// The same into `buf`, reusing its memory (a frame after a frame of the same size
/// allocates nothing for the buffers). With `depth_only` only the depth is written and
/// buf.triangle is left empty (a shadow map's depth pass). `on_tile` (optional) is called
/// for each tile once it is drawn: a caller shading the tile there finds its buffers and
/// triangles still in cache.
void rasterize(const std::vector<RasterTriangle>& tris, int width, int height, RasterBuffer& buf,
               int threads = 0, bool depth_only = false, const TileDone* on_tile = nullptr);

/// The barycentric coordinates (alpha, beta, gamma) of screen point (px, py) (in pixels)
/// in triangle t's screen-space corners: linear in screen space, summing to 1. They are
/// the lecture's alpha, beta, gamma.
glm::dvec3 screen_barycentrics(const RasterTriangle& t, double px, double py);

/// The source-triangle barycentrics of the surface point seen at (px, py): with
/// `perspective` the lecture's perspective-correct interpolation
///   s = (a s0 / w0 + b s1 / w1 + c s2 / w2) / (a / w0 + b / w1 + c / w2)
/// applied to the corners' weights (so to every attribute, which is linear in them);
/// without, the screen-space blend a s0 + b s1 + c s2 (the artifact, for teaching).
/// Points outside the triangle extrapolate its planes (as the helper pixels of a GPU's
/// 2 x 2 quads do).
glm::vec3 source_barycentrics(const RasterTriangle& t, double px, double py, bool perspective);

/// source_barycentrics of one triangle set up once for many points: its numerator N and
/// denominator D are planes in screen space (the lecture's sums a s_k / w_k and a / w_k),
/// kept relative to corner 0, so a point costs two plane evaluations and a division.
struct SourcePlanes {
    SourcePlanes() = default;
    SourcePlanes(const RasterTriangle& t, bool perspective);
    glm::vec3 at(double px, double py) const {
        const double dx = px - rx, dy = py - ry;
        const glm::dvec3 n = n0 + nx * dx + ny * dy;
        return glm::vec3(n / (d0 + ddx * dx + ddy * dy));
    }
    double rx = 0.0, ry = 0.0;  // corner 0 in pixels
    glm::dvec3 n0{0.0}, nx{0.0}, ny{0.0};
    double d0 = 1.0, ddx = 0.0, ddy = 0.0;
};

}  // namespace texgraph
