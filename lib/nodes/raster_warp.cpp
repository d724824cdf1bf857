// Warp family of the filters: slope_blur (a raster node: it averages its input along a path
// that follows a slope's gradient), warp (displaced by the gradient of an intensity: a raster
// stage for the gradient, the input looked up point-wise) and directional_warp (displaced in
// the direction of an angle input: point-wise, no buffer).
//
// Which are raster nodes, and why:
// - slope_blur reads its input at `samples` + 1 points around each point: baked once into a
//   buffer and sampled bilinearly, that is one evaluation of the input per texel instead of
//   samples + 1.
// - warp needs the gradient of its intensity, which point-wise costs four evaluations of the
//   intensity graph (central differences) per point. As a raster node the intensity is baked
//   once per texel and differentiated in the buffer; the input itself is then evaluated at
//   the displaced points (exact, not a bilinear sample of a buffer, and with no halo to
//   bound, however far it moves).
// - directional_warp's displacement is a function of its inputs' values at the same point:
//   evaluated point-wise, it costs one evaluation of each input and needs no buffer at all.
//
// Common principles (as raster.cpp's): distances in domain units (uv in 2D bakes), gradients
// in value per domain unit, so that the look does not depend on the bake's size; every texel
// computed from the texels it depends on in a fixed order, whatever the split; wrapping in a
// tileable graph, the edge repeated otherwise.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "graph/stage.hpp"
#include "nodes/nodes.hpp"
#include "nodes/raster_common.hpp"
#include "parallel/parallel.hpp"

namespace texgraph {

namespace {

/// Bilinear lookups in one slice of a buffer at texel coordinates (texel centres at whole
/// numbers): indices inside the buffer's box are read directly, others through
/// StageBuffer::offset (which wraps or clamps as the grid says), so the values are those of
/// StageBuffer::at.
class SliceView {
public:
    SliceView(const StageBuffer& b, int k)
        : m_buf(b),
          m_lo0(b.box().lo[0]),
          m_lo1(b.box().lo[1]),
          m_n0(b.extent()[0]),
          m_n1(b.extent()[1]),
          m_slice(static_cast<size_t>(b.offset(2, k)) * m_n0 * m_n1) {}

    /// The four texels around (x, y) and the weights along x and y.
    struct Corners {
        size_t i00, i10, i01, i11;
        float wx, wy;
    };
    Corners corners(float x, float y) const {
        const float fx = std::floor(x), fy = std::floor(y);
        const int i = static_cast<int>(fx), j = static_cast<int>(fy);
        const size_t x0 = ox(i), x1 = ox(i + 1), y0 = oy(j) * m_n0, y1 = oy(j + 1) * m_n0;
        return {m_slice + y0 + x0, m_slice + y0 + x1, m_slice + y1 + x0, m_slice + y1 + x1, x - fx, y - fy};
    }
    float value(int c, const Corners& q) const {
        const float* p = m_buf.plane(c);
        const float a = p[q.i00], b = p[q.i10], cc = p[q.i01], dd = p[q.i11];
        return (a + q.wx * (b - a)) * (1.0f - q.wy) + (cc + q.wx * (dd - cc)) * q.wy;
    }
    float at(int c, int i, int j) const { return m_buf.plane(c)[m_slice + oy(j) * m_n0 + ox(i)]; }

private:
    size_t ox(int i) const {
        const int o = i - m_lo0;
        return static_cast<size_t>(o >= 0 && o < m_n0 ? o : m_buf.offset(0, i));
    }
    size_t oy(int j) const {
        const int o = j - m_lo1;
        return static_cast<size_t>(o >= 0 && o < m_n1 ? o : m_buf.offset(1, j));
    }
    const StageBuffer& m_buf;
    int m_lo0, m_lo1, m_n0, m_n1;
    size_t m_slice;
};

/// The gradient (d/du, d/dv, in value per domain unit) of plane 0 of `in` by central
/// differences, over `box` (in must hold it grown by a texel in x and y).
StageBuffer gradient(const StageBuffer& in, const TexelBox& box, float scale) {
    const StageGrid& g = in.grid();
    StageBuffer grad(g, box, 2);
    const float sx = static_cast<float>(0.5 * texels_per_unit(g, 0)) * scale;
    const float sy = static_cast<float>(0.5 * texels_per_unit(g, 1)) * scale;
    const auto e = grad.extent();
    const size_t rows = static_cast<size_t>(e[1]) * e[2];
    parallel::parallel_for_ranges(size_t{0}, rows, 16, [&](size_t rb, size_t re) {
        for (size_t r = rb; r != re; ++r) {
            const int j = box.lo[1] + static_cast<int>(r % e[1]);
            const int k = box.lo[2] + static_cast<int>(r / e[1]);
            float* gu = grad.plane(0) + r * e[0];
            float* gv = grad.plane(1) + r * e[0];
            for (int t = 0; t < e[0]; ++t) {
                const int i = box.lo[0] + t;
                gu[t] = (in.at(0, i + 1, j, k) - in.at(0, i - 1, j, k)) * sx;
                gv[t] = (in.at(0, i, j + 1, k) - in.at(0, i, j - 1, k)) * sy;
            }
        }
    });
    return grad;
}

// ---------------------------------------------------------------------------------------
// slope_blur: the mean (or minimum, maximum) of the input along a path that follows the
// slope's gradient from each point.

enum class SlopeMode { Blur, Min, Max };

SlopeMode slope_mode(const std::string& s) {
    return s == "min" ? SlopeMode::Min : s == "max" ? SlopeMode::Max : SlopeMode::Blur;
}

class SlopeBlurNode final : public RasterNode {
public:
    explicit SlopeBlurNode(const NodeArgs& a)
        : RasterNode({a.input("input"), a.input("slope")}),
          m_intensity(a.number("intensity")),
          m_samples(a.integer("samples")),
          m_mode(slope_mode(a.choice("mode"))),
          m_resolution(a.integer("resolution")) {}

    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }

    TexelBox input_box(const StageGrid& g, const TexelBox& out) const override {
        // The path stays within |intensity| of its start; bilinear lookups of the input and of
        // the gradient add a texel, the gradient's differences another.
        const auto r = reach(g);
        return grow(out, {r[0] + 2, r[1] + 2, 0});
    }

    size_t scratch_bytes(const StageGrid& g, const TexelBox& out, int) const override {
        const auto r = reach(g);
        return normalise(g, grow(out, {r[0] + 1, r[1] + 1, 0})).count() * 2 * sizeof(float);
    }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        const StageGrid& g = out.grid();
        const auto r = reach(g);
        const StageBuffer grad =
            gradient(*inputs[1], normalise(g, grow(out.box(), {r[0] + 1, r[1] + 1, 0})), 1.0f);
        // Each step: intensity / samples along the gradient, its length (in domain units) at
        // most 1 where the slope is steeper than 1 per domain unit: in texels along x and y.
        const int n = m_samples;
        const float step = static_cast<float>(m_intensity / n);
        const float tx = static_cast<float>(texels_per_unit(g, 0)),
                    ty = static_cast<float>(texels_per_unit(g, 1));
        const auto e = out.extent();
        const TexelBox& ob = out.box();
        const size_t rows = static_cast<size_t>(e[1]) * e[2];
        const int channels = out.channels();
        const SlopeMode mode = m_mode;
        parallel::parallel_for_ranges(size_t{0}, rows, 1, [&](size_t rb, size_t re) {
            float acc[3];
            for (size_t row = rb; row != re; ++row) {
                const int j = ob.lo[1] + static_cast<int>(row % e[1]);
                const int k = ob.lo[2] + static_cast<int>(row / e[1]);
                const SliceView gview(grad, k), iview(in, k);
                for (int t = 0; t < e[0]; ++t) {
                    float x = static_cast<float>(ob.lo[0] + t), y = static_cast<float>(j);
                    for (int c = 0; c < channels; ++c)
                        acc[c] = iview.at(c < in.channels() ? c : 0, ob.lo[0] + t, j);
                    for (int s = 0; s < n; ++s) {
                        const SliceView::Corners g = gview.corners(x, y);
                        const float gu = gview.value(0, g), gv = gview.value(1, g);
                        const float len = std::sqrt(gu * gu + gv * gv);
                        const float f = len > 1.0f ? step / len : step;
                        x += f * gu * tx;
                        y += f * gv * ty;
                        const SliceView::Corners q = iview.corners(x, y);
                        for (int c = 0; c < channels; ++c) {
                            const float v = iview.value(c < in.channels() ? c : 0, q);
                            acc[c] = mode == SlopeMode::Blur  ? acc[c] + v
                                     : mode == SlopeMode::Min ? std::min(acc[c], v)
                                                              : std::max(acc[c], v);
                        }
                    }
                    const size_t at = row * e[0] + static_cast<size_t>(t);
                    for (int c = 0; c < channels; ++c)
                        out.plane(c)[at] =
                            mode == SlopeMode::Blur ? acc[c] / static_cast<float>(n + 1) : acc[c];
                }
            }
        });
    }

private:
    /// How far (whole texels, rounded up) the path may go along x and y.
    std::array<int, 2> reach(const StageGrid& g) const {
        const double d = std::fabs(m_intensity);
        return {static_cast<int>(std::ceil(d * texels_per_unit(g, 0))) + 1,
                static_cast<int>(std::ceil(d * texels_per_unit(g, 1))) + 1};
    }
    double m_intensity;
    int m_samples;
    SlopeMode m_mode;
    int m_resolution;
};

// ---------------------------------------------------------------------------------------
// warp: the input at p + strength * gradient(intensity)(p). The stage holds the displacement.

class WarpNode final : public RasterNode {
public:
    explicit WarpNode(const NodeArgs& a)
        : RasterNode({a.input("intensity")}),
          m_input(a.input("input")),
          m_strength(static_cast<float>(a.number("strength"))),
          m_resolution(a.integer("resolution")) {}

    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }
    TexelBox input_box(const StageGrid&, const TexelBox& out) const override { return grow(out, {1, 1, 0}); }
    size_t scratch_bytes(const StageGrid&, const TexelBox&, int) const override { return 0; }
    int buffer_channels(int) const override { return 2; }
    std::vector<InputRef> point_inputs() const override { return {m_input}; }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer d = gradient(*inputs[0], out.box(), m_strength);
        std::copy_n(d.plane(0), 2 * out.count(), out.plane(0));
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        Value d = ctx.alloc(2);
        if (const StageBuffer* buf = stage_buffer(ctx)) {
            buf->sample(b, d);
        } else {
            std::fill_n(d.mutable_plane(0), b.n, 0.0f);
            std::fill_n(d.mutable_plane(1), b.n, 0.0f);
        }
        Block moved = ctx.derive(b, b.z_const, b.z_value, b.period);
        float* x = moved.storage.mutable_plane(0);
        float* y = moved.storage.mutable_plane(1);
        float* z = moved.storage.mutable_plane(2);
        const float* dx = d.plane(0);
        const float* dy = d.plane(1);
        for (size_t i = 0; i < b.n; ++i) {
            x[i] = b.x[i] + dx[i];
            y[i] = b.y[i] + dy[i];
        }
        std::copy_n(b.z, b.n, z);
        const Value v = ctx.input(m_input, moved);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), b.n, out.mutable_plane(c));
    }

private:
    InputRef m_input;
    float m_strength;
    int m_resolution;
};

// ---------------------------------------------------------------------------------------
// directional_warp: the input at p + intensity(p) * (cos angle(p), sin angle(p)), point-wise.

class DirectionalWarpNode final : public NodeImpl {
public:
    explicit DirectionalWarpNode(const NodeArgs& a)
        : m_input(a.input("input")), m_angle(a.input("angle")), m_intensity(a.input("intensity")) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value angle = ctx.input(m_angle, b), amount = ctx.input(m_intensity, b);
        Block moved = ctx.derive(b, b.z_const, b.z_value, b.period);
        float* x = moved.storage.mutable_plane(0);
        float* y = moved.storage.mutable_plane(1);
        float* z = moved.storage.mutable_plane(2);
        const float* an = angle.plane(0);
        const float* am = amount.plane(0);
        constexpr double kRadians = M_PI / 180.0;
        for (size_t i = 0; i < b.n; ++i) {
            const double r = an[i] * kRadians;
            x[i] = b.x[i] + static_cast<float>(am[i] * std::cos(r));
            y[i] = b.y[i] + static_cast<float>(am[i] * std::sin(r));
        }
        std::copy_n(b.z, b.n, z);
        const Value v = ctx.input(m_input, moved);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), b.n, out.mutable_plane(c));
    }

private:
    InputRef m_input, m_angle, m_intensity;
};

}  // namespace

void register_raster_warp_nodes(NodeRegistry& r) {
    {
        NodeType t = raster_type(
            "slope_blur",
            "Smears the input along the slopes of a `slope` map, as Substance's Slope Blur: from each "
            "point a path of `samples` steps follows the slope's gradient (uphill for a positive "
            "intensity, so the input flows downhill; downhill for a negative one), and the result is "
            "the mean (or the minimum, maximum) of the input at the path's samples + 1 points. The "
            "path is |intensity| long where the slope is steeper than 1 per uv unit and shorter in "
            "proportion where it is flatter; it does not move where the slope is flat. In 3D bakes, "
            "in each slice.",
            {required_input("input", InputType::Any, "The value to smear."),
             required_input("slope", InputType::Float, "The map whose gradient the paths follow."),
             number_field("intensity", 0.03, -1, 1,
                          "The path's length in uv units (volume units in 3D bakes); its sign picks the "
                          "direction. The cost does not grow with it, but the halo a region bake "
                          "computes does."),
             integer_field("samples", 8, 1, 64, "Steps along the path (the cost per texel)."),
             enum_field("mode", "blur", {"blur", "min", "max"},
                        "What the path's values make: their mean, minimum or maximum.")});
        t.create = [](const NodeArgs& a) { return std::make_unique<SlopeBlurNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "warp",
            "",  // set below: its input is not the buffer
            {required_input("input", InputType::Any, "The value to warp."),
             required_input("intensity", InputType::Float, "The map whose gradient displaces the lookup."),
             number_field("strength", 0.005, -10, 10,
                          "The displacement in uv units per unit of gradient (intensity per uv unit).")});
        t.input_periods = [](const NodeArgs&, const Period& own) {
            // The input at the node's own points, moved; the intensity baked over the domain.
            if (same_period(own, Period{1, 1, 1})) return std::vector<Period>{own};
            return std::vector<Period>{own, Period{1, 1, 1}};
        };
        t.description =
            "Displaces the lookup of the input by the gradient of an `intensity` map: the input at p + "
            "strength * grad(intensity)(p), the gradient in intensity per uv unit by central "
            "differences one texel of the stage apart, sampled bilinearly. A raster node for its "
            "intensity (baked once into a buffer, then differentiated, instead of four evaluations per "
            "point); the input is evaluated point-wise at the displaced points, exactly. A region bake "
            "computes the stages under the input over the whole domain. In 3D bakes, in each slice.";
        t.create = [](const NodeArgs& a) { return std::make_unique<WarpNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "directional_warp";
        t.group = "filter";
        t.description =
            "Displaces the lookup of the input in a direction given by an angle input: the input at p + "
            "intensity(p) * (cos angle(p), sin angle(p)). Point-wise (its displacement is its inputs' "
            "values at the same point, so it needs no buffer); tiles when its inputs do.";
        t.fields = {
            required_input("input", InputType::Any, "The value to warp."),
            input_field("angle", InputType::Float, 0, "The direction in degrees: 0 along u, 90 along v."),
            input_field("intensity", InputType::Float, 0.05,
                        "The displacement in uv units (volume units in 3D bakes)."),
        };
        t.fixed_output = InputType::Any;
        t.create = [](const NodeArgs& a) { return std::make_unique<DirectionalWarpNode>(a); };
        r.add(std::move(t));
    }
}

}  // namespace texgraph
