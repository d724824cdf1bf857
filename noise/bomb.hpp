#pragma once
// Kernels of texture bombing (lib/nodes/bombing.cpp): which points of a run of points one
// bomb covers, in the bomb's local coordinates, and the coverage of its built-in shapes.
//
// Common promises of this header:
// - The vector kernels (Highway dynamic dispatch, noise/simd.hpp) give exactly the
//   results of the scalar references below on every instruction set: they use the same
//   operations in the same order (multiplies and adds are never fused, sqrt is exact).
// - Each output depends only on its own point; any finite or non-finite input is safe.

#include <cstddef>
#include <cstdint>

namespace texgraph::noise {

/// Slack, in elements, past the n points of the kernels' inputs (which vector loads may
/// read) and past the counts of their outputs (which vector stores may write).
inline constexpr size_t kBombSlack = 64;

/// The cell grid at `cells` per unit along one axis: g = v[i] * cells + 0 (no negative
/// zero), pinned to 0 where |g| >= 2^40 or g is NaN (such points can meet no bomb, and their
/// cell index stays defined); cell[i] = floor(g), a whole number, and frac[i] = g - cell[i],
/// in [0, 1] (1 where a tiny negative g rounds up). n must be a multiple of kBlockGranule
/// (noise/simd.hpp).
void bomb_grid(float cells, const float* v, size_t n, float* frac, float* cell);
void bomb_grid_reference(float cells, const float* v, size_t n, float* frac, float* cell);

/// Where runs of points in one cell begin: the indices i < n, in order, with i = 0 or
/// (gx, gy, gz)[i] != (gx, gy, gz)[i - 1], are written to starts; returns how many (1 or
/// more for n >= 1). Inputs readable, and starts writable, kBombSlack elements past n.
size_t bomb_runs(const float* gx, const float* gy, const float* gz, size_t n, uint32_t* starts);
size_t bomb_runs_reference(const float* gx, const float* gy, const float* gz, size_t n, uint32_t* starts);

/// The smallest and largest of v[0, n), n >= 1, for finite v without negative zeros (as
/// bomb_grid's frac); v readable kBombSlack elements past n.
void bomb_range(const float* v, size_t n, float& lo, float& hi);
void bomb_range_reference(const float* v, size_t n, float& lo, float& hi);

/// One bomb as the points of a run see it: its centre in the run's cell units, and the
/// matrix taking an offset from the centre to the bomb's local coordinates.
struct BombFrame {
    float bx = 0, by = 0, bz = 0;
    float m00 = 1, m01 = 0, m10 = 0, m11 = 1, inv_scale = 1;
    bool volume = false;
};

/// Local coordinates of the points (fx[i], fy[i], fz[i]), i < n, seen from the bomb:
///   lx = m00 * (fx - bx) + m01 * (fy - by) + 0.5,  ly = m10 * (fx - bx) + m11 * (fy - by) + 0.5,
///   lz = (fz - bz) * inv_scale + 0.5 in a volume (0.5 otherwise).
/// The points inside the unit box [0, 1]^3 are written, in order, to lx, ly, lz and their
/// indices first + i to sel; returns how many. lz is written only in a volume. The inputs
/// must be readable, and the outputs writable, kBombSlack elements past n.
size_t bomb_cover(const BombFrame& bomb, const float* fx, const float* fy, const float* fz, size_t n,
                  int32_t first, float* lx, float* ly, float* lz, int32_t* sel);
size_t bomb_cover_reference(const BombFrame& bomb, const float* fx, const float* fy, const float* fz,
                            size_t n, int32_t first, float* lx, float* ly, float* lz, int32_t* sel);

enum class BombShape { Disc, Square, Ellipse };

/// The coverage of a built-in shape at local coordinates: with u = 2l - 1 per axis
/// (uz = 0 on a plane), d is |u| for a disc, |(ux, uy / aspect, uz)| for an ellipse and
/// max |u_i| for a square; coverage is 0 for d > 1, 1 when softness is 0, and otherwise
/// the smoothstep of t = clamp((1 - d) / softness, 0, 1): t * t * (3 - 2 t). lz is read only
/// in a volume; inputs readable and alpha writable kBombSlack elements past n.
struct BombShapeParams {
    BombShape shape = BombShape::Disc;
    float aspect = 1.0f;
    float softness = 0.0f;
    bool volume = false;
};
void bomb_alpha(const BombShapeParams& shape, const float* lx, const float* ly, const float* lz, size_t n,
                float* alpha);
void bomb_alpha_reference(const BombShapeParams& shape, const float* lx, const float* ly, const float* lz,
                          size_t n, float* alpha);

/// The most fragments a point keeps in a topmost stack (bomb_topmost).
inline constexpr int kBombMaxFragments = 8;

/// One bomb of a topmost stack: where it is, the colour it paints (per channel) and what a
/// point whose front bomb it is reads (its random value and id).
struct BombLayer {
    BombFrame frame;
    float colour[3] = {1, 1, 1};
    float value = 0, id = 0;
    bool front = true;  // false: never a point's front bomb (its value and id are not read)
};

/// The layers' shape, and a factor on every layer's coverage (applied when `scaled`).
struct BombStackParams {
    BombShapeParams shape;
    bool scaled = false;
    float scale = 1.0f;
};

/// Topmost compositing of bombs at the points (fx[i], fy[i], fz[i]), i < n. layers[0, count)
/// are in stacking order, front first. Per point, a layer's fragment is its coverage a: that
/// of `shape` at the point's local coordinates in the layer's frame (exactly as bomb_cover and
/// bomb_alpha compute them), times `scale` when `scaled`, where the point is inside the
/// layer's unit box; the layer paints the point when a > 0. The point keeps its first
/// fragments in stacking order, at most kBombMaxFragments and none behind the first opaque
/// one (a >= 1), and composites them back to front over zero:
///   acc = acc * (1 - a) + colour[c] * a
/// into out[c][i] for each c < channels (0 to 3). front_value[i] and front_id[i] (when not
/// null) get the value and id of the point's first fragment's layer when that layer has
/// `front`, and 0 otherwise. Outputs are written for i < n only; the inputs must be readable
/// kBombSlack elements past n (fz is read only for layers in a volume).
void bomb_topmost(const BombStackParams& params, const BombLayer* layers, size_t count, const float* fx,
                  const float* fy, const float* fz, size_t n, int channels, float* const* out,
                  float* front_value, float* front_id);
void bomb_topmost_reference(const BombStackParams& params, const BombLayer* layers, size_t count,
                            const float* fx, const float* fy, const float* fz, size_t n, int channels,
                            float* const* out, float* front_value, float* front_id);

}  // namespace texgraph::noise
