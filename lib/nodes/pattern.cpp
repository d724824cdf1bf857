// Pattern family: geometric patterns of the point (checker, bricks, gradients, shapes) and
// `tile`, which repeats its input.
//
// Tiling. The lattice patterns (checker, bricks) make their cells repeat with the block's
// domain period: their counts are integers in a tileable graph (rounded, with a warning, as
// perlin rounds its frequency) and cell indices wrap with the number of cells across the
// period, so per-cell values (a brick's random value) match across the wrap. A shape repeats
// with the domain period (one copy per tile, wrapping around its edges). A gradient tiles
// only for some settings, and `check` says when it does not.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "nodes/lattice.hpp"
#include "nodes/nodes.hpp"
#include "noise/hash.hpp"

namespace texgraph {

namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

/// floor(v) as an integer; NaN and far-away points (where float cells are meaningless
/// anyway) are clamped so that the conversion stays defined.
int64_t cell_of(float v) {
    constexpr float kBig = 4.0e18f;
    const float c = v < kBig ? (v > -kBig ? v : -kBig) : kBig;  // NaN -> -kBig
    return static_cast<int64_t>(std::floor(c));
}

/// atan2(y, x) to within 3e-7 radians (a least-squares minimax fit of atan on [0, 1] by an
/// odd polynomial of degree 13), several times cheaper than std::atan2: 5e-8 turns, far
/// below what a 16-bit output resolves. Shapes only use it to pick a sector, where either
/// neighbour gives the same distance anyway.
float approx_atan2(float y, float x) {
    const float ax = std::fabs(x), ay = std::fabs(y);
    const float hi = std::max(ax, ay), lo = std::min(ax, ay);
    const float a = hi > 0.0f ? lo / hi : 0.0f, s = a * a;
    float p = 0.00681584598f;
    p = p * s - 0.0336163567f;
    p = p * s + 0.0796375193f;
    p = p * s - 0.132340915f;
    p = p * s + 0.198080097f;
    p = p * s - 0.333173892f;
    p = p * s + 0.999996118f;
    float r = p * a;
    if (ay > ax) r = 1.57079637f - r;
    if (x < 0.0f) r = 3.14159274f - r;
    return y < 0.0f ? -r : r;
}

/// i mod m in [0, m), for m >= 1.
int64_t wrap_index(int64_t i, int64_t m) {
    if (static_cast<uint64_t>(i) < static_cast<uint64_t>(m)) return i;  // the common case: no division
    const int64_t r = i % m;
    return r < 0 ? r + m : r;
}

/// Cells across a domain period of `period` for `count` cells per unit: what cell indices
/// wrap with (at least 1).
int64_t cells_across(double count, double period) {
    const double c = std::fabs(count * period);
    if (!(c < 4.0e18)) return int64_t{1} << 62;
    return std::max<int64_t>(1, std::llround(c));
}

/// Warns when a count field (a number or, for vectors, each component) is rounded to an
/// integer so that the pattern tiles.
void warn_rounded_counts(const NodeArgs& a, NodeReporter& r, const std::string& field) {
    const auto v = a.vector(field);
    bool rounded = false;
    for (double c : v) rounded = rounded || tiling_count(c) != c;
    if (!rounded) return;
    std::string to;
    for (int k = 0; k < 3; ++k) to += (k ? ", " : "") + format_field_number(tiling_count(v[k]));
    const bool same = v[0] == v[1] && v[1] == v[2];
    r.warning(field, "is rounded to " + (same ? format_field_number(tiling_count(v[0])) : "[" + to + "]") +
                         " so that the texture tiles (set \"tileable\": false to keep it)");
}

double max_abs(const std::array<double, 3>& v) {
    return std::max({std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])});
}

// ---------------------------------------------------------------------------------------
// checker

class CheckerNode final : public NodeImpl {
public:
    explicit CheckerNode(const NodeArgs& a) : m_a(a.input("a")), m_b(a.input("b")), m_tileable(a.tileable) {
        const auto s = a.vector("squares");
        for (int k = 0; k < 3; ++k) m_n[k] = a.tileable ? tiling_count(s[k]) : s[k];
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value va = ctx.input(m_a, b), vb = ctx.input(m_b, b);
        // Cell indices wrap with the cells across the period. For an even number of cells
        // that changes no parity (and is skipped); for an odd one it puts the seam between
        // two squares of one colour (check warns).
        int64_t wrap[3] = {0, 0, 0};
        if (m_tileable)
            for (int k = 0; k < 3; ++k) {
                const int64_t cells = cells_across(m_n[k], b.period[k]);
                wrap[k] = cells % 2 != 0 ? cells : 0;
            }
        auto index = [&](int k, float v) {
            const int64_t i = cell_of(static_cast<float>(m_n[k]) * v);
            return wrap[k] ? wrap_index(i, wrap[k]) : i;
        };
        Value parity = ctx.alloc(1);
        float* odd = parity.mutable_plane(0);
        const int64_t z_const_index = b.z_const ? index(2, b.z_value) : 0;
        for (size_t i = 0; i < b.n; ++i) {
            const int64_t iz = b.z_const ? z_const_index : index(2, b.z[i]);
            odd[i] = static_cast<float>((index(0, b.x[i]) + index(1, b.y[i]) + iz) & 1);
        }
        for (int c = 0; c < out.channels(); ++c) {
            const float *pa = va.plane(c), *pb = vb.plane(c);
            float* o = out.mutable_plane(c);
            for (size_t i = 0; i < b.n; ++i) o[i] = odd[i] != 0.0f ? pb[i] : pa[i];
        }
    }

private:
    InputRef m_a, m_b;
    bool m_tileable;
    double m_n[3];
};

void check_checker(const NodeArgs& a, NodeReporter& r) {
    if (!a.tileable) return;
    warn_rounded_counts(a, r, "squares");
    const auto s = a.vector("squares");
    for (int k = 0; k < 3; ++k)
        if (static_cast<int64_t>(tiling_count(s[k])) % 2 != 0) {
            r.warning("squares", std::string("has an odd count along ") + "xyz"[k] + " (" +
                                     format_field_number(tiling_count(s[k])) +
                                     "): the texture tiles, but with two squares of one colour side by side "
                                     "across the seam (an even count alternates across it)");
            return;
        }
}

// ---------------------------------------------------------------------------------------
// bricks

enum class BrickOutput { Height, Mask, Random, Id };

BrickOutput brick_output(const std::string& s) {
    return s == "mask"     ? BrickOutput::Mask
           : s == "random" ? BrickOutput::Random
           : s == "id"     ? BrickOutput::Id
                           : BrickOutput::Height;
}

class BricksNode final : public NodeImpl {
public:
    explicit BricksNode(const NodeArgs& a)
        : m_columns(a.integer("columns")),
          m_rows(a.integer("rows")),
          m_offset(static_cast<float>(a.number("offset"))),
          m_half_mortar(static_cast<float>(0.5 * a.number("mortar"))),
          m_bevel(static_cast<float>(a.number("bevel"))),
          m_variation(static_cast<float>(a.number("variation"))),
          m_output(brick_output(a.choice("output"))),
          m_seed(noise::mix64(static_cast<uint64_t>(a.integer("seed")))),
          m_tileable(a.tileable) {}

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        // Indices wrap with the bricks across the period, so a brick cut by the tile's edge
        // is one brick (one random value) on both sides. Without tiling the random values
        // never repeat; ids always count bricks within a unit (or period).
        const int64_t cols_p = cells_across(m_columns, b.period[0]);
        const int64_t rows_p = cells_across(m_rows, b.period[1]);
        const float c = static_cast<float>(m_columns), r = static_cast<float>(m_rows);
        const float w = 1.0f / c, h = 1.0f / r;
        // Locals, not members: the compiler cannot tell that writes to o leave them alone.
        const float offset = m_offset, half_mortar = m_half_mortar, bevel = m_bevel, variation = m_variation;
        const float inv_bevel = bevel > 0.0f ? 1.0f / bevel : 0.0f;
        const float inv_count = 1.0f / static_cast<float>(static_cast<double>(cols_p) * rows_p);
        const bool tileable = m_tileable;
        const BrickOutput output = m_output;
        float* o = out.mutable_plane(0);
        for (size_t i = 0; i < b.n; ++i) {
            const float fy = b.y[i] * r;
            const int64_t row = cell_of(fy);
            const int64_t row_w = wrap_index(row, rows_p);
            // Odd rows shift by `offset` bricks (running bond at 0.5).
            const float fx = b.x[i] * c - ((tileable ? row_w : row) & 1 ? offset : 0.0f);
            const int64_t col = cell_of(fx);
            const int64_t col_w = wrap_index(col, cols_p);
            // Distance to the brick cell's nearest edge, in texture units; the mortar takes
            // half its width from each side of a joint.
            const float lx = (fx - static_cast<float>(col)) * w, ly = (fy - static_cast<float>(row)) * h;
            const float edge = std::min(std::min(lx, w - lx), std::min(ly, h - ly)) - half_mortar;
            const float mask =
                bevel > 0.0f ? std::clamp(edge * inv_bevel, 0.0f, 1.0f) : (edge > 0.0f ? 1.0f : 0.0f);
            switch (output) {
                case BrickOutput::Mask:
                    o[i] = mask;
                    break;
                case BrickOutput::Random:
                    o[i] = random(tileable ? col_w : col, tileable ? row_w : row);
                    break;
                case BrickOutput::Height:
                    o[i] = mask * (1.0f - variation * random(tileable ? col_w : col, tileable ? row_w : row));
                    break;
                case BrickOutput::Id:
                    o[i] = static_cast<float>(row_w * cols_p + col_w) * inv_count;
                    break;
            }
        }
    }

private:
    /// A brick's random value in [0, 1): 24 bits of a hash of the seed and its indices.
    float random(int64_t col, int64_t row) const {
        const uint64_t h =
            noise::mix64(noise::mix64(m_seed + static_cast<uint64_t>(col)) + static_cast<uint64_t>(row));
        return static_cast<float>(h >> 40) * 0x1p-24f;
    }

    int m_columns, m_rows;
    float m_offset, m_half_mortar, m_bevel, m_variation;
    BrickOutput m_output;
    uint64_t m_seed;
    bool m_tileable;
};

void check_bricks(const NodeArgs& a, NodeReporter& r) {
    const double w = 1.0 / a.integer("columns"), h = 1.0 / a.integer("rows");
    if (a.number("mortar") >= std::min(w, h))
        r.warning("mortar", "is at least as wide as a brick (" + format_field_number(std::min(w, h)) +
                                "): every point is mortar");
    if (!a.tileable) return;
    const double offset = a.number("offset");
    if (a.integer("rows") % 2 != 0 && offset != std::round(offset))
        r.warning("rows",
                  "is odd with a row offset: the texture tiles, but the rows on either side of the "
                  "seam are both unshifted (an even count alternates across it)");
}

// ---------------------------------------------------------------------------------------
// gradient

enum class GradientMode { Linear, Radial, Angular };
enum class Extend { Clamp, Repeat, Mirror };

class GradientNode final : public NodeImpl {
public:
    explicit GradientNode(const NodeArgs& a) {
        const std::string& m = a.choice("mode");
        m_mode = m == "radial"    ? GradientMode::Radial
                 : m == "angular" ? GradientMode::Angular
                                  : GradientMode::Linear;
        const std::string& e = a.choice("extend");
        m_extend = e == "clamp" ? Extend::Clamp : e == "mirror" ? Extend::Mirror : Extend::Repeat;
        const auto c = a.vector("center"), d = a.vector("direction");
        for (int k = 0; k < 3; ++k) {
            m_center[k] = static_cast<float>(c[k]);
            m_direction[k] = static_cast<float>(d[k]);
        }
        m_inv_radius = static_cast<float>(1.0 / a.number("radius"));
        m_turn = static_cast<float>(a.number("rotation") / 360.0);
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        float* o = out.mutable_plane(0);
        const float cx = m_center[0], cy = m_center[1], cz = m_center[2];
        switch (m_mode) {
            case GradientMode::Linear: {
                const float dx = m_direction[0], dy = m_direction[1], dz = m_direction[2];
                for (size_t i = 0; i < b.n; ++i)
                    o[i] = 0.5f + dx * (b.x[i] - cx) + dy * (b.y[i] - cy) + dz * (b.z[i] - cz);
                break;
            }
            case GradientMode::Radial:
                for (size_t i = 0; i < b.n; ++i) {
                    const float dx = b.x[i] - cx, dy = b.y[i] - cy, dz = b.z[i] - cz;
                    o[i] = std::sqrt(dx * dx + dy * dy + dz * dz) * m_inv_radius;
                }
                break;
            case GradientMode::Angular:
                for (size_t i = 0; i < b.n; ++i) {
                    float t = approx_atan2(b.y[i] - cy, b.x[i] - cx) * (1.0f / kTwoPi) - m_turn;
                    t -= std::floor(t);
                    o[i] = t < 1.0f ? t : 0.0f;  // -tiny - floor gives 1.0f: the same direction as 0
                }
                return;  // already in [0, 1)
        }
        switch (m_extend) {
            case Extend::Clamp:
                for (size_t i = 0; i < b.n; ++i) o[i] = std::clamp(o[i], 0.0f, 1.0f);
                break;
            case Extend::Repeat:
                for (size_t i = 0; i < b.n; ++i) o[i] -= std::floor(o[i]);
                break;
            case Extend::Mirror:
                for (size_t i = 0; i < b.n; ++i) {
                    const float h = 0.5f * o[i];
                    o[i] = 1.0f - std::fabs(2.0f * (h - std::floor(h)) - 1.0f);  // triangle wave of period 2
                }
                break;
        }
    }

private:
    GradientMode m_mode;
    Extend m_extend;
    float m_center[3], m_direction[3];
    float m_inv_radius, m_turn;
};

void check_gradient(const NodeArgs& a, NodeReporter& r) {
    if (!a.tileable) return;
    const std::string& mode = a.choice("mode");
    if (mode != "linear") {
        r.warning("mode", "'" + mode +
                              "' does not tile: the gradient is cut at the tile's edges (set \"tileable\": "
                              "false to silence this)");
        return;
    }
    const auto d = a.vector("direction");
    const std::string& extend = a.choice("extend");
    bool tiles = true;
    for (double v : d) {
        if (extend == "clamp") tiles = tiles && v == 0.0;
        if (extend == "repeat") tiles = tiles && v == std::round(v);
        if (extend == "mirror") tiles = tiles && v == 2.0 * std::round(v / 2.0);
    }
    if (!tiles)
        r.warning("direction", "makes the gradient stop tiling: with extend '" + extend +
                                   "' it tiles only for " +
                                   (extend == "clamp"    ? std::string("a zero direction")
                                    : extend == "repeat" ? std::string("integer components")
                                                         : std::string("even integer components")));
}

// ---------------------------------------------------------------------------------------
// shape

enum class ShapeKind { Disc, Polygon, Star };

/// A shape's outline in its local frame, where X' points at the first vertex.
struct ShapeGeometry {
    float radius = 0.0f;
    int sectors = 1;
    float inv_sector = 0.0f;
    float apothem = 0.0f, half_edge = 0.0f;        // polygon: the edge x = apothem, |y| <= half_edge
    float bx = 0.0f, by = 0.0f, inv_edge2 = 0.0f;  // star: the inner vertex B, 1 / |B - A|^2
    const float* turn_cos = nullptr;               // rotations by -s sectors
    const float* turn_sin = nullptr;

    /// Signed distance to the outline (negative inside) of the point (u, v).
    template <ShapeKind K>
    float signed_distance(float u, float v) const {
        if constexpr (K == ShapeKind::Disc) {
            return std::sqrt(u * u + v * v) - radius;
        } else {
            // Fold the point into the sector about X' (the outline is symmetric under its
            // rotations and, within a sector, under the reflection v -> -v). The angle is in
            // [-pi, pi], so the sector index is at most one period out of range.
            const float offset = K == ShapeKind::Polygon ? 0.5f : 0.0f;
            int s = static_cast<int>(std::floor(approx_atan2(v, u) * inv_sector - offset + 0.5f));
            s += s < 0 ? sectors : 0;
            s -= s >= sectors ? sectors : 0;
            const float x = turn_cos[s] * u - turn_sin[s] * v;
            const float y = std::fabs(turn_sin[s] * u + turn_cos[s] * v);
            if constexpr (K == ShapeKind::Polygon) {
                // Beyond the end of the edge the vertex is nearest.
                if (y <= half_edge) return x - apothem;
                const float ex = x - apothem, ey = y - half_edge;
                return std::sqrt(ex * ex + ey * ey);
            } else {
                // Star: distance to the segment from A = (R, 0) to B; inside on the origin's side.
                const float ex = bx - radius, ey = by;
                const float wx = x - radius, wy = y;
                const float t = std::clamp((wx * ex + wy * ey) * inv_edge2, 0.0f, 1.0f);
                const float qx = wx - ex * t, qy = wy - ey * t;
                const float d = std::sqrt(qx * qx + qy * qy);
                return ex * wy - ey * wx > 0.0f ? -d : d;
            }
        }
    }
};

class ShapeNode final : public NodeImpl {
public:
    ShapeNode(const ShapeNode&) = delete;  // m_geometry points into the tables
    ShapeNode& operator=(const ShapeNode&) = delete;
    explicit ShapeNode(const NodeArgs& a) : m_tileable(a.tileable) {
        const std::string& k = a.choice("kind");
        m_kind = k == "polygon" ? ShapeKind::Polygon : k == "star" ? ShapeKind::Star : ShapeKind::Disc;
        const auto c = a.vector("center");
        m_cx = static_cast<float>(c[0]);
        m_cy = static_cast<float>(c[1]);
        m_softness = static_cast<float>(a.number("softness"));
        // Local frame: X' points at the first vertex, which rotation 0 puts straight up in
        // the image (towards -v; v runs downward), and positive angles turn it clockwise on
        // screen (from +x towards +y).
        const double rot = (a.number("rotation") - 90.0) * M_PI / 180.0;
        m_cos = static_cast<float>(std::cos(rot));
        m_sin = static_cast<float>(std::sin(rot));
        const double radius = a.number("size");
        const int sectors = m_kind == ShapeKind::Polygon ? a.integer("sides")
                            : m_kind == ShapeKind::Star  ? a.integer("points")
                                                         : 1;
        const double sector = 2.0 * M_PI / sectors;
        ShapeGeometry& g = m_geometry;
        g.radius = static_cast<float>(radius);
        g.sectors = sectors;
        g.inv_sector = static_cast<float>(1.0 / sector);
        // Polygon: the edge of the sector about X', at the apothem, half as long as an edge.
        g.apothem = static_cast<float>(radius * std::cos(sector / 2));
        g.half_edge = static_cast<float>(radius * std::sin(sector / 2));
        // Star: the edge from the outer point (R, 0) to the inner vertex B at half a sector.
        const double inner = radius * a.number("inner_radius");
        g.bx = static_cast<float>(inner * std::cos(sector / 2));
        g.by = static_cast<float>(inner * std::sin(sector / 2));
        const double edge2 = std::pow(g.bx - g.radius, 2) + std::pow(g.by, 2);
        g.inv_edge2 = edge2 > 0.0 ? static_cast<float>(1.0 / edge2) : 0.0f;
        for (int s = 0; s < sectors; ++s) {
            // Polygon: by -s - 1/2 sectors, so that the edge midpoint is on X'.
            const double ang = -(s + (m_kind == ShapeKind::Polygon ? 0.5 : 0.0)) * sector;
            m_turn_cos.push_back(static_cast<float>(std::cos(ang)));
            m_turn_sin.push_back(static_cast<float>(std::sin(ang)));
        }
        g.turn_cos = m_turn_cos.data();
        g.turn_sin = m_turn_sin.data();
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        switch (m_kind) {
            case ShapeKind::Disc:
                return eval_kind<ShapeKind::Disc>(b, out.mutable_plane(0));
            case ShapeKind::Polygon:
                return eval_kind<ShapeKind::Polygon>(b, out.mutable_plane(0));
            case ShapeKind::Star:
                return eval_kind<ShapeKind::Star>(b, out.mutable_plane(0));
        }
    }

private:
    template <ShapeKind K>
    void eval_kind(const Block& b, float* o) const {
        // Locals, not members: the compiler cannot tell that writes to o leave them alone.
        const ShapeGeometry g = m_geometry;
        const float cx = m_cx, cy = m_cy, cs = m_cos, sn = m_sin, soft = m_softness;
        const float px = static_cast<float>(b.period[0]), py = static_cast<float>(b.period[1]);
        const float ipx = 1.0f / px, ipy = 1.0f / py;
        const float inv_soft = soft > 0.0f ? 1.0f / soft : 0.0f;
        const bool wrap = m_tileable;
        for (size_t i = 0; i < b.n; ++i) {
            float dx = b.x[i] - cx, dy = b.y[i] - cy;
            if (wrap) {  // the nearest copy of the shape: one per domain period
                dx -= px * std::floor(dx * ipx + 0.5f);
                dy -= py * std::floor(dy * ipy + 0.5f);
            }
            const float sd = g.signed_distance<K>(cs * dx + sn * dy, -sn * dx + cs * dy);
            o[i] = soft > 0.0f ? std::clamp(0.5f - sd * inv_soft, 0.0f, 1.0f) : (sd < 0.0f ? 1.0f : 0.0f);
        }
    }

    ShapeKind m_kind;
    bool m_tileable;
    float m_cx, m_cy, m_softness, m_cos, m_sin;
    ShapeGeometry m_geometry;
    std::vector<float> m_turn_cos, m_turn_sin;
};

void check_shape(const NodeArgs& a, NodeReporter& r) {
    if (!a.tileable) return;
    const double reach = a.number("size") + a.number("softness") / 2;
    if (2.0 * reach > 1.0)
        r.warning("size",
                  "makes the shape wider than the tile: its copies in neighbouring tiles are cut "
                  "where they meet (set \"tileable\": false for a single, uncut shape)");
}

// ---------------------------------------------------------------------------------------
// tile

/// Repeats its input count times per axis: the input is evaluated at fract(count * p).
///
/// Why fract(count * p) and not count * p: at count * p the input would see a domain of
/// period count, so a tileable noise would build count times more cells and never repeat;
/// that is a scale (transform does it). Evaluating at fract(count * p) shows the input's own
/// unit square count times, so its input sees the unit domain (period 1) whatever the
/// node's own period, and a tileable input joins seamlessly across every copy. The copies
/// are count times smaller, which stretches the input's sample spacing by that much.
class TileNode final : public NodeImpl {
public:
    explicit TileNode(const NodeArgs& a) : m_input(a.input("input")) {
        const auto c = a.vector("count");
        for (int k = 0; k < 3; ++k) m_count[k] = static_cast<float>(a.tileable ? tiling_count(c[k]) : c[k]);
        m_stretch = std::max({m_count[0], m_count[1], m_count[2]});
    }

    static float fract(float v) {
        const float f = v - std::floor(v);
        return f < 1.0f ? f : 0.0f;  // -tiny - floor rounds to 1.0f, the same as 0 in the input's unit
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        Block moved =
            ctx.derive(b, b.z_const, fract(m_count[2] * b.z_value), Period{1.0, 1.0, 1.0}, m_stretch);
        float* x = moved.storage.mutable_plane(0);
        float* y = moved.storage.mutable_plane(1);
        float* z = moved.storage.mutable_plane(2);
        for (size_t i = 0; i < b.n; ++i) {
            x[i] = fract(m_count[0] * b.x[i]);
            y[i] = fract(m_count[1] * b.y[i]);
            z[i] = fract(m_count[2] * b.z[i]);
        }
        const Value v = ctx.input(m_input, moved);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), b.n, out.mutable_plane(c));
    }

private:
    InputRef m_input;
    float m_count[3];
    float m_stretch;
};

}  // namespace

void register_pattern_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "checker";
        t.group = "pattern";
        t.description =
            "A checkerboard: 'a' on the squares whose cell indices floor(squares * p) sum to an even "
            "number (the square at the origin), 'b' on the others. In a 3D bake the cells are cubes; a "
            "2D bake is the z = 0 slice. In a tileable graph the counts are rounded to integers (an "
            "even count alternates across the seam).";
        t.fields = {
            vector_field("squares", {8, 8, 8}, 1e-3, 4096, "Squares per unit along x, y and z."),
            input_field("a", InputType::Any, 0.0,
                        "Value of the even squares: a number, [r, g, b] or a node."),
            input_field("b", InputType::Any, 1.0, "Value of the odd squares: a number, [r, g, b] or a node."),
        };
        t.fixed_output = InputType::Any;
        t.check = check_checker;
        t.bandwidth = [](const NodeArgs& a, double inputs) {
            // The square wave's fundamental is squares / 2 cycles per unit; its edges hold
            // more, which no sampling carries anyway.
            return std::max(inputs, max_abs(a.vector("squares")));
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<CheckerNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "bricks";
        t.group = "pattern";
        t.description =
            "A brick wall in the xy plane (extruded along z): columns x rows brick cells per unit, odd "
            "rows shifted by 'offset' bricks, bricks separated by mortar joints. 'output' chooses "
            "height (the mask times 1 - variation * random), mask (1 on bricks, 0 in the mortar, with "
            "a linear bevel), random (a value in [0, 1) per brick, constant over the brick and its "
            "mortar) or id (the brick's index / number of bricks, in [0, 1)). Tiles: indices wrap "
            "with the tile.";
        t.fields = {
            integer_field("columns", 4, 1, 4096, "Bricks per unit along x."),
            integer_field("rows", 8, 1, 4096, "Rows of bricks per unit along y."),
            number_field("offset", 0.5, 0.0, 1.0, "Shift of odd rows, in bricks (0.5: running bond)."),
            number_field("mortar", 0.01, 0.0, 1.0, "Width of the joints between bricks, in texture units."),
            number_field("bevel", 0.0, 0.0, 1.0,
                         "Width over which the mask rises from 0 at a brick's edge to 1, in texture units "
                         "(0: hard edges)."),
            number_field("variation", 0.25, 0.0, 1.0,
                         "How much each brick's height is lowered at random (height output)."),
            enum_field("output", "height", {"height", "mask", "random", "id"}, "What the node returns."),
            seed_field(),
        };
        t.fields.back().doc = "Random seed of the per-brick values.";
        t.fixed_output = InputType::Float;
        t.check = check_bricks;
        t.bandwidth = [](const NodeArgs& a, double) {
            return static_cast<double>(std::max(a.integer("columns"), a.integer("rows")));
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<BricksNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "gradient";
        t.group = "pattern";
        t.description =
            "A gradient t, mapped to [0, 1] by 'extend'. linear: t = 0.5 + direction . (p - center) "
            "(t = u by default); radial: t = |p - center| / radius (spherical in 3D); angular: the "
            "angle of p about the centre in the xy plane, in turns from +x towards +y (clockwise on "
            "screen, v runs downward), minus rotation / 360, in [0, 1). Only linear gradients tile: "
            "with extend 'repeat' and integer direction components, or 'mirror' and even ones.";
        t.fields = {
            enum_field("mode", "linear", {"linear", "radial", "angular"}, "The kind of gradient."),
            vector_field("center", {0.5, 0.5, 0.0}, -1e6, 1e6,
                         "Centre: where a linear gradient is 0.5, a radial one 0, the angular one's pivot. "
                         "A 2D bake is the z = 0 slice: 3D radial gradients usually want z = 0.5."),
            vector_field("direction", {1, 0, 0}, -1e4, 1e4,
                         "Linear: the direction of increase; its length is the number of 0-to-1 ramps per "
                         "unit."),
            number_field("radius", 0.5, 1e-6, 1e6, "Radial: the distance at which t reaches 1."),
            number_field("rotation", 0.0, -3600, 3600, "Angular: where t starts, in degrees from +x."),
            enum_field("extend", "repeat", {"repeat", "clamp", "mirror"},
                       "How t outside [0, 1] maps back: repeat (sawtooth), clamp, or mirror (back and "
                       "forth)."),
        };
        t.fixed_output = InputType::Float;
        t.check = check_gradient;
        t.bandwidth = [](const NodeArgs& a, double) {
            const std::string& mode = a.choice("mode");
            if (mode == "radial") return 1.0 / a.number("radius");
            if (mode == "angular") return 1.0;
            const auto d = a.vector("direction");
            return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<GradientNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "shape";
        t.group = "pattern";
        t.description =
            "A filled shape in the xy plane (extruded along z): 1 inside, 0 outside, with a linear edge "
            "of width 'softness' centred on the outline (which keeps the area). A disc, a regular "
            "polygon or a star, whose outer points lie at distance 'size' from the centre; rotation 0 "
            "puts a point straight up in the image. In a tileable graph the shape repeats with the "
            "tile (one copy per tile, wrapping around its edges).";
        t.fields = {
            enum_field("kind", "disc", {"disc", "polygon", "star"}, "The shape."),
            vector_field("center", {0.5, 0.5, 0.5}, -1e6, 1e6, "Centre of the shape, [x, y] (z is ignored)."),
            number_field("size", 0.35, 1e-6, 1e6,
                         "Radius of the disc, or of the circle through the polygon's vertices or the star's "
                         "points."),
            integer_field("sides", 6, 3, 256, "Polygon: number of sides."),
            integer_field("points", 5, 2, 256, "Star: number of points."),
            number_field("inner_radius", 0.5, 0.0, 1.0,
                         "Star: radius of the inner vertices, as a fraction of size."),
            number_field("rotation", 0.0, -3600, 3600, "Rotation in degrees, clockwise in the image."),
            number_field("softness", 0.005, 0.0, 1.0,
                         "Width of the anti-aliased edge, in texture units (0: a hard edge)."),
        };
        t.fixed_output = InputType::Float;
        t.check = check_shape;
        t.bandwidth = [](const NodeArgs& a, double) {
            return 1.0 / std::max(a.number("size"), a.number("softness"));
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<ShapeNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "tile";
        t.group = "pattern";
        t.description =
            "Repeats its input count times per axis: the input is evaluated at fract(count * p), so "
            "each copy shows the input's unit square. A tileable input joins seamlessly across the "
            "copies; in a tileable graph the counts are rounded to integers.";
        t.fields = {
            required_input("input", InputType::Any, "The texture to repeat (it sees coordinates in [0, 1))."),
            vector_field("count", {2, 2, 2}, 1, 4096, "Copies per unit along x, y and z."),
        };
        t.fixed_output = InputType::Any;
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            if (a.tileable) warn_rounded_counts(a, rep, "count");
        };
        // The input sees the unit domain, whatever this node's period (see TileNode).
        t.input_periods = [](const NodeArgs&, const Period&) {
            return std::vector<Period>{Period{1.0, 1.0, 1.0}};
        };
        t.bandwidth = [](const NodeArgs& a, double inputs) {
            const auto c = a.vector("count");
            double m = 0.0;
            for (double v : c) m = std::max(m, a.tileable ? tiling_count(v) : v);
            return inputs * m;
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<TileNode>(a); };
        r.add(std::move(t));
    }
}

}  // namespace texgraph
