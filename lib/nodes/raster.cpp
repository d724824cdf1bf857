// Filter family: raster nodes (graph/stage.hpp), which read their input as a buffer over the
// bake's domain and run a whole-buffer operation on it: Gaussian blur (and high pass and
// sharpen, built on it), directional blur, dilation and erosion (and edge detection, built
// on them), the Euclidean distance transform, and the histogram reductions.
//
// Common principles:
// - Sizes are in domain units (uv in 2D bakes, the volume's units in 3D bakes), never in
//   texels, so that the look does not depend on the bake's size. A texel of a W x H image is
//   1/W by 1/H of uv.
// - Every output texel is computed from the texels it depends on in a fixed order, whatever
//   the split between threads, region or slab: the blur's running sums restart at chunk
//   starts fixed by the absolute texel index, maxima and minima are exact, and the global
//   operations compute their statistics over the whole grid.
// - In a tileable graph every operation wraps around the tile; otherwise texels beyond the
//   edge repeat the edge.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <tuple>

#include "graph/stage.hpp"
#include "nodes/nodes.hpp"
#include "nodes/raster_common.hpp"
#include "parallel/parallel.hpp"
#include "parallel/uninit.hpp"

namespace texgraph {

namespace {

int wrap_index(int i, int n) {
    const int m = i % n;
    return m < 0 ? m + n : m;
}

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

StageGrid coarser_grid(const StageGrid& bake, int resolution) {
    int longest = 0;
    for (int a = 0; a < bake.dims; ++a) longest = std::max(longest, bake.size[a]);
    if (resolution <= 0 || resolution >= longest) return bake;
    StageGrid g = bake;
    const double scale = static_cast<double>(resolution) / longest;
    for (int a = 0; a < bake.dims; ++a)
        g.size[a] = std::max(1, static_cast<int>(std::lround(bake.size[a] * scale)));
    if (bake.spacing > 0.0f) g.spacing = g.block_texel();
    return g;
}

namespace {

// ---------------------------------------------------------------------------------------
// Separable passes along one axis, many lines (lanes) at a time.

constexpr int kLanes = 16;

/// One axis' operation on lines: the input range it reads for an output range (absolute
/// indices), and the computation over `lanes` lines laid out [index][lane].
struct AxisOp {
    virtual ~AxisOp() = default;
    virtual std::pair<int, int> needed(int oa, int ob) const = 0;
    /// in: [ia, ib) x lanes; out: [oa, ob) x lanes.
    virtual void apply(const float* in, int ia, float* out, int oa, int ob, int lanes) const = 0;
};

/// The result of `op` along axis a: `src` with its box's range along a replaced by
/// [oa, ob), every other range kept.
StageBuffer along_axis(const StageBuffer& src, int a, int oa, int ob, const AxisOp& op) {
    TexelBox box = src.box();
    box.lo[a] = oa;
    box.hi[a] = ob;
    StageBuffer dst(src.grid(), box, src.channels());
    const auto se = src.extent(), de = dst.extent();
    // Not a structured binding: the lambda below uses na, and clang 14 cannot capture bindings.
    const std::pair<int, int> needed = op.needed(oa, ob);
    const int na = needed.first, nb = needed.second;
    std::vector<int> map(static_cast<size_t>(nb - na));  // source offsets along a
    for (int i = na; i < nb; ++i) map[static_cast<size_t>(i - na)] = src.offset(a, i);
    const int in_len = nb - na, out_len = ob - oa;
    // Lines: every position of the other two axes; groups of kLanes consecutive ones along
    // the fastest other axis.
    const int b1 = a == 0 ? 1 : 0, b2 = a == 2 ? 1 : 2;  // the other axes, fastest first
    const int groups1 = (de[b1] + kLanes - 1) / kLanes;
    const size_t jobs = static_cast<size_t>(groups1) * de[b2] * src.channels();
    const size_t sstride[3] = {1, static_cast<size_t>(se[0]), static_cast<size_t>(se[0]) * se[1]};
    const size_t dstride[3] = {1, static_cast<size_t>(de[0]), static_cast<size_t>(de[0]) * de[1]};
    parallel::parallel_for_ranges(size_t{0}, jobs, 1, [&](size_t jb, size_t je) {
        std::vector<float> in(static_cast<size_t>(in_len) * kLanes),
            out(static_cast<size_t>(out_len) * kLanes);
        for (size_t job = jb; job != je; ++job) {
            const int c = static_cast<int>(job / (static_cast<size_t>(groups1) * de[b2]));
            const size_t rest = job % (static_cast<size_t>(groups1) * de[b2]);
            const int p2 = static_cast<int>(rest / groups1);
            const int g1 = static_cast<int>(rest % groups1) * kLanes;
            const int lanes = std::min(kLanes, de[b1] - g1);
            // The other axes' offsets: the same positions in src and dst (their ranges are
            // the same boxes).
            const float* sp = src.plane(c);
            float* dp = dst.plane(c);
            const size_t sbase =
                static_cast<size_t>(g1) * sstride[b1] + static_cast<size_t>(p2) * sstride[b2];
            const size_t dbase =
                static_cast<size_t>(g1) * dstride[b1] + static_cast<size_t>(p2) * dstride[b2];
            for (int i = 0; i < in_len; ++i) {
                const float* row = sp + sbase + static_cast<size_t>(map[static_cast<size_t>(i)]) * sstride[a];
                float* t = in.data() + static_cast<size_t>(i) * kLanes;
                for (int l = 0; l < lanes; ++l) t[l] = row[static_cast<size_t>(l) * sstride[b1]];
                for (int l = lanes; l < kLanes; ++l) t[l] = 0.0f;
            }
            op.apply(in.data(), na, out.data(), oa, ob, kLanes);
            for (int i = 0; i < out_len; ++i) {
                float* row = dp + dbase + static_cast<size_t>(i) * dstride[a];
                const float* t = out.data() + static_cast<size_t>(i) * kLanes;
                for (int l = 0; l < lanes; ++l) row[static_cast<size_t>(l) * dstride[b1]] = t[l];
            }
        }
    });
    return dst;
}

// ---------------------------------------------------------------------------------------
// blur: three box passes per axis, each a running sum restarted at fixed chunk starts.

/// The radii of three boxes whose succession approximates a Gaussian of standard deviation
/// sigma texels (widths w and w + 2, as many of each as match the variance best).
std::array<int, 3> box_radii(double sigma) {
    const int n = 3;
    const double ideal = std::sqrt(12.0 * sigma * sigma / n + 1.0);
    int wl = static_cast<int>(std::floor(ideal));
    if (wl % 2 == 0) --wl;
    wl = std::max(wl, 1);
    const int wu = wl + 2;
    const double mi = (12.0 * sigma * sigma - n * wl * wl - 4.0 * n * wl - 3.0 * n) / (-4.0 * wl - 4.0);
    const int m = std::clamp(static_cast<int>(std::lround(mi)), 0, n);
    std::array<int, 3> r{};
    for (int i = 0; i < n; ++i) r[static_cast<size_t>(i)] = ((i < m ? wl : wu) - 1) / 2;
    return r;
}

/// The running sums restart every `chunk` texels: long enough that their start costs about
/// a quarter of the slide, whatever the radius.
int chunk_for(int r) { return std::max(256, 4 * (2 * r + 1)); }

struct BoxBlurAxis final : AxisOp {
    std::array<int, 3> radii{};
    int n = 1;  // the grid's size along the axis
    bool wrap = false;

    /// The first texel of the chunk holding absolute index p, and the first of the next.
    std::pair<int, int> chunk(int p, int len) const {
        if (wrap) {
            const int m = wrap_index(p, n), base = p - m;
            const int c = m / len * len;
            return {base + c, base + std::min(c + len, n)};
        }
        const int c = floor_div(p, len) * len;
        return {c, c + len};
    }
    std::pair<int, int> pass_needed(int k, int oa, int ob) const {
        const int r = radii[static_cast<size_t>(k)];
        if (r == 0) return {oa, ob};
        return {chunk(oa, chunk_for(r)).first - r, ob + r};
    }
    std::pair<int, int> needed(int oa, int ob) const override {
        for (int k = 2; k >= 0; --k) std::tie(oa, ob) = pass_needed(k, oa, ob);
        return {oa, ob};
    }
    void apply(const float* in, int ia, float* out, int oa, int ob, int lanes) const override {
        (void)lanes;  // always kLanes: padded lanes are zeros, computed and dropped
        constexpr size_t L = kLanes;
        // The ranges of the passes' results, last first.
        std::array<std::pair<int, int>, 4> range;
        range[3] = {oa, ob};
        for (int k = 2; k >= 0; --k)
            range[static_cast<size_t>(k)] = pass_needed(k, range[k + 1].first, range[k + 1].second);
        (void)ia;  // == range[0].first
        std::vector<float> a(in, in + static_cast<size_t>(range[0].second - range[0].first) * L), b;
        for (int k = 0; k < 3; ++k) {
            const int r = radii[static_cast<size_t>(k)];
            const auto [pa, pb] = range[static_cast<size_t>(k)];
            const auto [qa, qb] = range[static_cast<size_t>(k) + 1];
            b.resize(static_cast<size_t>(qb - qa) * L);
            if (r == 0) {
                std::copy_n(a.data() + static_cast<size_t>(qa - pa) * L, b.size(), b.data());
            } else {
                const int len = chunk_for(r);
                const double inv = 1.0 / (2 * r + 1);
                const float* av = a.data() - static_cast<ptrdiff_t>(pa) * static_cast<ptrdiff_t>(L);
                float* bv = b.data() - static_cast<ptrdiff_t>(qa) * static_cast<ptrdiff_t>(L);
                double s[L];
                auto slide = [&](int p) {  // the window centred at p to the one at p + 1
                    const float* add = av + static_cast<ptrdiff_t>(p + r + 1) * static_cast<ptrdiff_t>(L);
                    const float* sub = av + static_cast<ptrdiff_t>(p - r) * static_cast<ptrdiff_t>(L);
                    for (size_t l = 0; l < L; ++l)
                        s[l] += static_cast<double>(add[l]) - static_cast<double>(sub[l]);
                };
                for (int i = qa; i < qb;) {
                    const auto [cs, next] = chunk(i, len);
                    const int ce = std::min(next, qb);
                    for (size_t l = 0; l < L; ++l) s[l] = 0.0;
                    for (int j = cs - r; j <= cs + r; ++j) {
                        const float* v = av + static_cast<ptrdiff_t>(j) * static_cast<ptrdiff_t>(L);
                        for (size_t l = 0; l < L; ++l) s[l] += v[l];
                    }
                    for (int p = cs; p < i; ++p) slide(p);
                    for (int p = i; p < ce; ++p) {
                        float* o = bv + static_cast<ptrdiff_t>(p) * static_cast<ptrdiff_t>(L);
                        for (size_t l = 0; l < L; ++l) o[l] = static_cast<float>(s[l] * inv);
                        if (p + 1 < ce) slide(p);
                    }
                    i = ce;
                }
            }
            std::swap(a, b);
        }
        std::copy_n(a.data(), static_cast<size_t>(ob - oa) * L, out);
    }
};

/// What a blur node makes of the blurred input b and the input x.
enum class BlurMode { Blur, HighPass, Sharpen };

/// The blur levels a non-uniform blur blends between: radius * l / (kBlurLevels - 1) for
/// l = 0 (the input itself) to kBlurLevels - 1 (the full radius).
constexpr int kBlurLevels = 5;

/// Whether the blur node's radius_map is a connection (a non-uniform blur).
bool has_radius_map(const NodeArgs& a, BlurMode mode) {
    return mode == BlurMode::Blur && !a.input("radius_map").is_constant();
}

std::vector<InputRef> blur_inputs(const NodeArgs& a, BlurMode mode) {
    if (has_radius_map(a, mode)) return {a.input("input"), a.input("radius_map")};
    return {a.input("input")};
}

/// A constant radius_map scales the radius (clamped to [0, 1]); 1 keeps it.
double radius_scale(const NodeArgs& a, BlurMode mode) {
    if (mode != BlurMode::Blur || has_radius_map(a, mode)) return 1.0;
    const double c = a.input("radius_map").constant[0];
    return c >= 1.0 ? 1.0 : std::max(c, 0.0);
}

class BlurNode final : public RasterNode {
public:
    BlurNode(const NodeArgs& a, BlurMode mode)
        : RasterNode(blur_inputs(a, mode)),
          m_radius(a.number("radius") * radius_scale(a, mode)),
          m_resolution(a.integer("resolution")),
          m_mode(mode),
          m_amount(mode == BlurMode::Sharpen ? a.number("amount") : 0.0),
          m_map(has_radius_map(a, mode)) {}

    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }

    TexelBox input_box(const StageGrid& g, const TexelBox& out) const override {
        TexelBox in = out;
        for (int l = m_map ? 1 : kBlurLevels - 1; l < kBlurLevels; ++l) {
            TexelBox lb = out;
            for (int a = 0; a < g.dims; ++a)
                std::tie(lb.lo[a], lb.hi[a]) = axis(g, a, level_radius(l)).needed(out.lo[a], out.hi[a]);
            in = box_union(in, lb);
        }
        return in;
    }

    size_t scratch_bytes(const StageGrid& g, const TexelBox& out, int channels) const override {
        const size_t passes = 2 * normalise(g, input_box(g, out)).count();
        const size_t levels = m_map ? (kBlurLevels - 1) * out.count() : 0;
        return (passes + levels) * static_cast<size_t>(channels) * sizeof(float);
    }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        if (m_map) return blend_levels(in, *inputs[1], out);
        const StageBuffer blurred = blur(in, out.box(), m_radius);
        const StageBuffer* src = &blurred;
        if (m_mode == BlurMode::Blur) {
            for (int c = 0; c < out.channels(); ++c)
                std::copy_n(src->plane(c < src->channels() ? c : 0), out.count(), out.plane(c));
            return;
        }
        // The input at the result's texels, against the blurred input.
        const auto e = out.extent();
        const float amount = static_cast<float>(m_amount);
        const bool high_pass = m_mode == BlurMode::HighPass;
        for (int c = 0; c < out.channels(); ++c) {
            const int ic = c < in.channels() ? c : 0;
            const float* bl = src->plane(c < src->channels() ? c : 0);
            float* o = out.plane(c);
            size_t t = 0;
            for (int k = 0; k < e[2]; ++k)
                for (int j = 0; j < e[1]; ++j)
                    for (int i = 0; i < e[0]; ++i, ++t) {
                        const float x =
                            in.at(ic, out.box().lo[0] + i, out.box().lo[1] + j, out.box().lo[2] + k);
                        o[t] = high_pass ? x - bl[t] + 0.5f : x + amount * (x - bl[t]);
                    }
        }
    }

private:
    double level_radius(int l) const { return m_radius * l / (kBlurLevels - 1); }

    /// `in` blurred at `radius` over `box`, separably.
    StageBuffer blur(const StageBuffer& in, const TexelBox& box, double radius) const {
        const StageGrid& g = in.grid();
        StageBuffer cur;
        const StageBuffer* src = &in;
        for (int a = 0; a < g.dims; ++a) {
            cur = along_axis(*src, a, box.lo[a], box.hi[a], axis(g, a, radius));
            src = &cur;
        }
        return cur;
    }

    /// The non-uniform blur: at each texel, the blend of the two blur levels around
    /// radius_map (clamped to [0, 1]) times the radius.
    void blend_levels(const StageBuffer& in, const StageBuffer& map, StageBuffer& out) const {
        std::vector<StageBuffer> levels;
        for (int l = 1; l < kBlurLevels; ++l) levels.push_back(blur(in, out.box(), level_radius(l)));
        const auto e = out.extent();
        const TexelBox& ob = out.box();
        const size_t rows = static_cast<size_t>(e[1]) * e[2];
        parallel::parallel_for_ranges(size_t{0}, rows, 16, [&](size_t rb, size_t re) {
            for (size_t r = rb; r != re; ++r) {
                const int j = ob.lo[1] + static_cast<int>(r % e[1]);
                const int k = ob.lo[2] + static_cast<int>(r / e[1]);
                for (int i = 0; i < e[0]; ++i) {
                    const size_t t = r * e[0] + static_cast<size_t>(i);
                    const float m = std::clamp(map.at(0, ob.lo[0] + i, j, k), 0.0f, 1.0f);
                    const float q = m * (kBlurLevels - 1);
                    const int l = std::min(static_cast<int>(q), kBlurLevels - 2);
                    const float f = q - static_cast<float>(l);
                    for (int c = 0; c < out.channels(); ++c) {
                        const int ic = c < in.channels() ? c : 0;
                        const float lo = l == 0 ? in.at(ic, ob.lo[0] + i, j, k)
                                                : levels[static_cast<size_t>(l) - 1].plane(ic)[t];
                        const float hi = levels[static_cast<size_t>(l)].plane(ic)[t];
                        out.plane(c)[t] = lo + f * (hi - lo);
                    }
                }
            }
        });
    }

    BoxBlurAxis axis(const StageGrid& g, int a, double radius) const {
        BoxBlurAxis op;
        op.radii = box_radii(radius * texels_per_unit(g, a));
        op.n = g.size[a];
        op.wrap = g.wrap;
        return op;
    }
    double m_radius;
    int m_resolution;
    BlurMode m_mode;
    double m_amount;
    bool m_map;
};

// ---------------------------------------------------------------------------------------
// dilate / erode: the maximum (minimum) over a round element, as rows of the element's
// cross-section, each a running maximum over a window (van Herk / Gil-Werman).

/// dilate, erode, or edge_detect: the mask's dilation minus its erosion (by half the width).
enum class Morphology { Dilate, Erode, Edges };

class MorphologyNode final : public RasterNode {
public:
    MorphologyNode(const NodeArgs& a, Morphology op)
        : RasterNode({a.input("input")}),
          m_radius(op == Morphology::Edges ? 0.5 * a.number("width") : a.number("radius")),
          m_resolution(a.integer("resolution")),
          m_op(op),
          m_threshold(op == Morphology::Edges ? static_cast<float>(a.number("threshold")) : 0.0f) {}

    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }

    TexelBox input_box(const StageGrid& g, const TexelBox& out) const override {
        std::array<int, 3> r{0, 0, 0};
        for (int a = 0; a < g.dims; ++a) r[static_cast<size_t>(a)] = reach(g, a);
        return grow(out, r);
    }

    size_t scratch_bytes(const StageGrid& g, const TexelBox& out, int) const override {
        if (m_op != Morphology::Edges) return 0;
        return (normalise(g, input_box(g, out)).count() + 2 * out.count()) * sizeof(float);
    }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        if (m_op != Morphology::Edges) return morph(*inputs[0], out, m_op == Morphology::Dilate);
        // The mask (input above the threshold), its dilation and erosion.
        const StageBuffer& in = *inputs[0];
        StageBuffer mask(in.grid(), in.box(), 1), hi(out.grid(), out.box(), 1), lo(out.grid(), out.box(), 1);
        for (size_t i = 0; i < mask.count(); ++i)
            mask.plane(0)[i] = in.plane(0)[i] > m_threshold ? 1.0f : 0.0f;
        morph(mask, hi, true);
        morph(mask, lo, false);
        for (size_t i = 0; i < out.count(); ++i) out.plane(0)[i] = hi.plane(0)[i] - lo.plane(0)[i];
    }

private:
    void morph(const StageBuffer& in, StageBuffer& out, bool dil) const {
        const StageGrid& g = out.grid();
        const auto e = out.extent();
        // The element's rows: (dy, dz) and the half-width along x there.
        struct Row {
            int dy, dz, w;
        };
        std::vector<Row> rows;
        const double ry = texels(g, 1), rz = g.dims == 3 ? texels(g, 2) : 0.0;
        const double rx = texels(g, 0);
        const int ny = reach(g, 1), nz = g.dims == 3 ? reach(g, 2) : 0;
        for (int dz = -nz; dz <= nz; ++dz)
            for (int dy = -ny; dy <= ny; ++dy) {
                const double qy = ry > 0 ? dy / ry : 0.0, qz = rz > 0 ? dz / rz : 0.0;
                const double left = 1.0 - qy * qy - qz * qz;
                if (left < 0.0) continue;
                rows.push_back({dy, dz, static_cast<int>(std::floor(rx * std::sqrt(left) + 1e-9))});
            }
        const int wmax = reach(g, 0);
        const size_t lines = static_cast<size_t>(e[1]) * e[2] * out.channels();
        auto better = [dil](float a, float b) { return dil ? std::max(a, b) : std::min(a, b); };
        const float worst =
            dil ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
        parallel::parallel_for_ranges(size_t{0}, lines, 1, [&](size_t lb, size_t le) {
            const size_t len = static_cast<size_t>(e[0]) + 2 * static_cast<size_t>(wmax);
            std::vector<float> line(len), pre(len), suf(len), acc(static_cast<size_t>(e[0]));
            std::vector<int> xmap(len);
            for (size_t i = 0; i < len; ++i)
                xmap[i] = in.offset(0, out.box().lo[0] - wmax + static_cast<int>(i));
            for (size_t li = lb; li != le; ++li) {
                const int c = static_cast<int>(li / (static_cast<size_t>(e[1]) * e[2]));
                const size_t rest = li % (static_cast<size_t>(e[1]) * e[2]);
                const int y = out.box().lo[1] + static_cast<int>(rest % e[1]);
                const int z = out.box().lo[2] + static_cast<int>(rest / e[1]);
                std::fill(acc.begin(), acc.end(), worst);
                const auto ie = in.extent();
                for (const Row& r : rows) {
                    const float* src =
                        in.plane(c < in.channels() ? c : 0) +
                        (static_cast<size_t>(in.offset(2, z + r.dz)) * ie[1] + in.offset(1, y + r.dy)) *
                            ie[0];
                    // The window [x - w, x + w] of this row, for every x of the output.
                    const int w = r.w, k = 2 * w + 1;
                    const size_t first = static_cast<size_t>(wmax - w), n = static_cast<size_t>(e[0]) + 2 * w;
                    for (size_t i = 0; i < n; ++i) line[i] = src[xmap[first + i]];
                    for (size_t i = 0; i < n; ++i)
                        pre[i] = i % static_cast<size_t>(k) == 0 ? line[i] : better(pre[i - 1], line[i]);
                    for (size_t i = n; i-- > 0;)
                        suf[i] = (i + 1) % static_cast<size_t>(k) == 0 || i + 1 == n
                                     ? line[i]
                                     : better(suf[i + 1], line[i]);
                    for (int x = 0; x < e[0]; ++x) {
                        const size_t s = static_cast<size_t>(x), t = s + static_cast<size_t>(k) - 1;
                        acc[s] = better(acc[s], better(suf[s], pre[t]));
                    }
                }
                float* dst = out.plane(c) + rest * e[0];
                std::copy(acc.begin(), acc.end(), dst);
            }
        });
    }

    /// The element's reach along axis a, in texels.
    int reach(const StageGrid& g, int a) const { return static_cast<int>(std::floor(texels(g, a) + 1e-9)); }
    /// The element's radius along axis a, in texels: edges are at least a texel wide.
    double texels(const StageGrid& g, int a) const {
        const double t = m_radius * texels_per_unit(g, a);
        return m_op == Morphology::Edges ? std::max(t, 1.0) : t;
    }
    double m_radius;
    int m_resolution;
    Morphology m_op;
    float m_threshold;
};

// ---------------------------------------------------------------------------------------
// directional_blur: the mean of the input along a segment through each point, sampled
// bilinearly at about one sample per texel of its length.

class DirectionalBlurNode final : public RasterNode {
public:
    explicit DirectionalBlurNode(const NodeArgs& a)
        : RasterNode({a.input("input")}),
          m_angle(a.number("angle") * M_PI / 180.0),
          m_length(a.number("length")),
          m_resolution(a.integer("resolution")) {}

    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }

    TexelBox input_box(const StageGrid& g, const TexelBox& out) const override {
        const auto d = half_segment(g);
        return grow(out, {static_cast<int>(std::ceil(std::fabs(d[0]))) + 1,
                          static_cast<int>(std::ceil(std::fabs(d[1]))) + 1, 0});
    }

    size_t scratch_bytes(const StageGrid&, const TexelBox&, int) const override { return 0; }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        const auto d = half_segment(out.grid());
        const int n = std::max(2, static_cast<int>(std::ceil(2.0 * std::hypot(d[0], d[1]))) + 1);
        const auto e = out.extent();
        const size_t rows = static_cast<size_t>(e[1]) * e[2] * out.channels();
        parallel::parallel_for_ranges(size_t{0}, rows, 1, [&](size_t rb, size_t re) {
            for (size_t r = rb; r != re; ++r) {
                const int c = static_cast<int>(r / (static_cast<size_t>(e[1]) * e[2]));
                const size_t rest = r % (static_cast<size_t>(e[1]) * e[2]);
                const int j = out.box().lo[1] + static_cast<int>(rest % e[1]);
                const int k = out.box().lo[2] + static_cast<int>(rest / e[1]);
                const int ic = c < in.channels() ? c : 0;
                float* dst = out.plane(c) + rest * e[0];
                for (int i = 0; i < e[0]; ++i) {
                    double sum = 0.0;
                    for (int s = 0; s < n; ++s) {
                        const double t = 2.0 * s / (n - 1) - 1.0;  // -1 to 1 along the segment
                        sum += bilinear(in, ic, out.box().lo[0] + i + t * d[0], j + t * d[1], k);
                    }
                    dst[i] = static_cast<float>(sum / n);
                }
            }
        });
    }

    /// The input at texel coordinates (x, y) (texel centres at whole numbers), slice k.
    static double bilinear(const StageBuffer& in, int c, double x, double y, int k) {
        const double fx = std::floor(x), fy = std::floor(y);
        const int i = static_cast<int>(fx), j = static_cast<int>(fy);
        const double wx = x - fx, wy = y - fy;
        const double a = in.at(c, i, j, k), b = in.at(c, i + 1, j, k);
        const double cc = in.at(c, i, j + 1, k), dd = in.at(c, i + 1, j + 1, k);
        return (a + wx * (b - a)) * (1.0 - wy) + (cc + wx * (dd - cc)) * wy;
    }

private:
    /// Half the segment, in texels along x and y.
    std::array<double, 2> half_segment(const StageGrid& g) const {
        return {0.5 * m_length * std::cos(m_angle) * texels_per_unit(g, 0),
                0.5 * m_length * std::sin(m_angle) * texels_per_unit(g, 1)};
    }
    double m_angle, m_length;
    int m_resolution;
};

// ---------------------------------------------------------------------------------------
// Global operations: the statistics of the whole grid, then a point-wise map.

/// The value at quantile q of `values` (sorted position round(q * (n - 1))); values is
/// reordered.
float quantile(std::vector<float>& values, double q) {
    if (values.empty()) return 0.0f;
    const size_t k = static_cast<size_t>(std::llround(std::clamp(q, 0.0, 1.0) * (values.size() - 1)));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
}

/// Writes f(channel, value) at every texel of `out` from `in` (which covers the whole grid).
template <class F>
void map_texels(const StageBuffer& in, StageBuffer& out, F f) {
    const auto e = out.extent();
    const size_t rows = static_cast<size_t>(e[1]) * e[2];
    parallel::parallel_for_ranges(size_t{0}, rows, 16, [&](size_t rb, size_t re) {
        for (size_t r = rb; r != re; ++r) {
            const int j = out.box().lo[1] + static_cast<int>(r % e[1]);
            const int k = out.box().lo[2] + static_cast<int>(r / e[1]);
            for (int c = 0; c < out.channels(); ++c) {
                const int ic = c < in.channels() ? c : 0;
                float* dst = out.plane(c) + r * e[0];
                for (int i = 0; i < e[0]; ++i) dst[i] = f(c, in.at(ic, out.box().lo[0] + i, j, k));
            }
        }
    });
}

/// A plane's values, copied.
std::vector<float> values_of(const StageBuffer& in, int c) {
    return std::vector<float>(in.plane(c), in.plane(c) + in.count());
}

class GlobalNode : public RasterNode {
public:
    explicit GlobalNode(const NodeArgs& a)
        : RasterNode({a.input("input")}), m_resolution(a.integer("resolution")) {}
    bool global() const override { return true; }
    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }
    TexelBox input_box(const StageGrid& g, const TexelBox&) const override { return TexelBox::whole(g); }
    size_t scratch_bytes(const StageGrid& g, const TexelBox&, int) const override {
        return TexelBox::whole(g).count() * sizeof(float);
    }

private:
    int m_resolution;
};

class AutoLevelsNode final : public GlobalNode {
public:
    explicit AutoLevelsNode(const NodeArgs& a)
        : GlobalNode(a), m_low(a.number("low")), m_high(a.number("high")) {}
    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        std::array<float, 3> lo{}, scale{};
        for (int c = 0; c < in.channels(); ++c) {
            float a, b;
            if (m_low <= 0.0 && m_high >= 1.0) {
                const auto [mn, mx] = std::minmax_element(in.plane(c), in.plane(c) + in.count());
                a = *mn;
                b = *mx;
            } else {
                std::vector<float> v = values_of(in, c);
                a = quantile(v, m_low);
                b = quantile(v, m_high);
            }
            lo[static_cast<size_t>(c)] = a;
            scale[static_cast<size_t>(c)] = b > a ? 1.0f / (b - a) : 0.0f;
        }
        map_texels(in, out, [&](int c, float v) {
            const size_t k = static_cast<size_t>(c < in.channels() ? c : 0);
            return std::clamp((v - lo[k]) * scale[k], 0.0f, 1.0f);
        });
    }

private:
    double m_low, m_high;
};

class HistogramScanNode final : public GlobalNode {
public:
    explicit HistogramScanNode(const NodeArgs& a)
        : GlobalNode(a), m_position(a.number("position")), m_contrast(a.number("contrast")) {}
    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        std::vector<float> v = values_of(in, 0);
        const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
        const float range = *mx - *mn;
        const float t = quantile(v, 1.0 - m_position);
        const float width = static_cast<float>(1.0 - m_contrast) * range;
        map_texels(in, out, [&](int, float x) {
            if (!(width > 0.0f)) return x >= t ? 1.0f : 0.0f;
            return std::clamp((x - t) / width + 0.5f, 0.0f, 1.0f);
        });
    }

private:
    double m_position, m_contrast;
};

class HistogramRangeNode final : public GlobalNode {
public:
    explicit HistogramRangeNode(const NodeArgs& a)
        : GlobalNode(a), m_range(a.number("range")), m_position(a.number("position")) {}
    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        const auto [mn, mx] = std::minmax_element(in.plane(0), in.plane(0) + in.count());
        const float lo = *mn, scale = *mx > *mn ? 1.0f / (*mx - *mn) : 0.0f;
        const float range = static_cast<float>(m_range), pos = static_cast<float>(m_position);
        map_texels(in, out, [&](int, float x) {
            const float n = scale > 0.0f ? (x - lo) * scale : 0.5f;
            return std::clamp(pos + (n - 0.5f) * range, 0.0f, 1.0f);
        });
    }

private:
    double m_range, m_position;
};

// ---------------------------------------------------------------------------------------
// distance_transform: the exact Euclidean distance transform (Felzenszwalb & Huttenlocher),
// one pass of lower envelopes of parabolas per axis.

/// d[p] = min over q of w (p - q)^2 + f[q], p in [0, n); wrapping: q over three periods.
/// v, fv, zz: scratch of 3n + 1.
void edt_line(const double* f, int n, double w, bool wrap, double* d, std::vector<int>& v,
              std::vector<double>& fv, std::vector<double>& zz) {
    const double inf = std::numeric_limits<double>::infinity();
    int k = -1;
    const int q0 = wrap ? -n : 0, q1 = wrap ? 2 * n : n;
    for (int q = q0; q < q1; ++q) {
        const double fq = f[wrap_index(q, n)];
        if (!(fq < inf)) continue;
        double s = -inf;
        while (k >= 0) {
            const int vk = v[static_cast<size_t>(k)];
            s = ((fq + w * q * q) - (fv[static_cast<size_t>(k)] + w * vk * vk)) / (2.0 * w * (q - vk));
            if (s <= zz[static_cast<size_t>(k)]) {
                --k;
                s = -inf;
            } else {
                break;
            }
        }
        ++k;
        v[static_cast<size_t>(k)] = q;
        fv[static_cast<size_t>(k)] = fq;
        zz[static_cast<size_t>(k)] = k == 0 ? -inf : s;
    }
    if (k < 0) {
        std::fill_n(d, n, inf);
        return;
    }
    int j = 0;
    for (int p = 0; p < n; ++p) {
        while (j < k && zz[static_cast<size_t>(j) + 1] < p) ++j;
        const double dx = p - v[static_cast<size_t>(j)];
        d[p] = w * dx * dx + fv[static_cast<size_t>(j)];
    }
}

/// Squared distances (domain units) from every texel of the whole grid to the nearest texel
/// where `set` is true.
UninitVector<double> squared_distances(const StageGrid& g, const UninitVector<uint8_t>& set, bool want) {
    const int W = g.size[0], H = g.size[1], D = g.dims == 3 ? g.size[2] : 1;
    const double inf = std::numeric_limits<double>::infinity();
    UninitVector<double> f(set.size());
    parallel::parallel_for_ranges(size_t{0}, set.size(), size_t{1} << 16, [&](size_t b, size_t e) {
        for (size_t i = b; i != e; ++i) f[i] = (set[i] != 0) == want ? 0.0 : inf;
    });
    const int n[3] = {W, H, D};
    const size_t stride[3] = {1, static_cast<size_t>(W), static_cast<size_t>(W) * H};
    for (int a = 0; a < g.dims; ++a) {
        const double t = g.texel_size(a), w = t * t;
        const int b1 = a == 0 ? 1 : 0, b2 = a == 2 ? 1 : 2;
        const size_t lines = static_cast<size_t>(n[b1]) * n[b2];
        parallel::parallel_for_ranges(size_t{0}, lines, 16, [&](size_t lb, size_t le) {
            const size_t len = static_cast<size_t>(n[a]);
            std::vector<double> line(len), out(len), fv(3 * len + 1), zz(3 * len + 1);
            std::vector<int> v(3 * len + 1);
            for (size_t li = lb; li != le; ++li) {
                const size_t base = (li % n[b1]) * stride[b1] + (li / n[b1]) * stride[b2];
                for (size_t p = 0; p < len; ++p) line[p] = f[base + p * stride[a]];
                edt_line(line.data(), n[a], w, g.wrap, out.data(), v, fv, zz);
                for (size_t p = 0; p < len; ++p) f[base + p * stride[a]] = out[p];
            }
        });
    }
    return f;
}

class DistanceTransformNode final : public GlobalNode {
public:
    explicit DistanceTransformNode(const NodeArgs& a)
        : GlobalNode(a), m_threshold(static_cast<float>(a.number("threshold"))), m_signed(a.flag("signed")) {}
    size_t scratch_bytes(const StageGrid& g, const TexelBox&, int) const override {
        return TexelBox::whole(g).count() * (m_signed ? 2 * sizeof(double) + 1 : sizeof(double) + 1);
    }
    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        const StageGrid& g = out.grid();
        UninitVector<uint8_t> set(in.count());
        parallel::parallel_for_ranges(size_t{0}, set.size(), size_t{1} << 16, [&](size_t b, size_t e) {
            for (size_t i = b; i != e; ++i) set[i] = in.plane(0)[i] > m_threshold ? 1 : 0;
        });
        const UninitVector<double> outside = squared_distances(g, set, true);
        UninitVector<double> inside;
        if (m_signed) inside = squared_distances(g, set, false);
        double diagonal = 0.0;
        for (int a = 0; a < g.dims; ++a) diagonal += std::pow(g.bounds[a + 3] - g.bounds[a], 2.0);
        diagonal = std::sqrt(diagonal);
        // The result over the whole grid, in `in`'s layout, then mapped into out's box.
        StageBuffer whole(g, TexelBox::whole(g), 1);
        parallel::parallel_for_ranges(size_t{0}, set.size(), size_t{1} << 16, [&](size_t b, size_t e) {
            for (size_t i = b; i != e; ++i) {
                const double d = set[i] && m_signed ? -std::sqrt(inside[i]) : std::sqrt(outside[i]);
                whole.plane(0)[i] = static_cast<float>(std::isfinite(d) ? d : (d < 0 ? -diagonal : diagonal));
            }
        });
        map_texels(whole, out, [](int, float v) { return v; });
    }

private:
    float m_threshold;
    bool m_signed;
};

}  // namespace

// ---------------------------------------------------------------------------------------

static FieldSpec resolution_field() {
    return integer_field("resolution", 0, 0, 65536,
                         "The stage's grid: 0 for the bake's (a texel per pixel or voxel); N for at most N "
                         "texels along the longest side, for speed (never finer than the bake).");
}

NodeType raster_type(std::string name, std::string description, std::vector<FieldSpec> fields) {
    NodeType t;
    t.name = std::move(name);
    t.group = "filter";
    t.description = std::move(description) +
                    " A raster node: its input is baked into a buffer over the bake's domain first "
                    "(docs/graph-format.md, \"Raster stages\").";
    t.fields = std::move(fields);
    t.fields.push_back(resolution_field());
    t.fixed_output = InputType::Any;
    // The input is baked over the domain itself, whatever period this node is sampled at.
    t.input_periods = [](const NodeArgs&, const Period&) { return std::vector<Period>{Period{1, 1, 1}}; };
    return t;
}

void register_raster_nodes(NodeRegistry& r) {
    {
        NodeType t = raster_type(
            "blur",
            "Gaussian blur of the input (float or colour), wrapping across the tile in a tileable graph. "
            "Three "
            "box passes per axis, so its cost does not depend on the radius; in 3D bakes a 3D blur.",
            {required_input("input", InputType::Any, "The value to blur."),
             number_field("radius", 0.02, 0, 1,
                          "The Gaussian's standard deviation in uv units (volume units in 3D bakes): a "
                          "fraction of the tile, so every bake size looks the same."),
             input_field("radius_map", InputType::Float, 1,
                         "Non-uniform blur: the radius at each point is `radius` times this (clamped to "
                         "[0, 1]), a blend of the two nearest of five blurs at 0, 1/4, 1/2, 3/4 and 1 "
                         "times the radius (so the cost stays independent of the radius, about four "
                         "blurs). A constant scales the radius.")});
        t.create = [](const NodeArgs& a) { return std::make_unique<BlurNode>(a, BlurMode::Blur); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "high_pass",
            "The input minus its Gaussian blur, plus 0.5: the detail finer than `radius`, around mid grey.",
            {required_input("input", InputType::Any, "The value to filter."),
             number_field("radius", 0.01, 0, 1,
                          "The blur's standard deviation in uv units (volume units in 3D bakes): detail "
                          "larger than this is removed.")});
        t.create = [](const NodeArgs& a) { return std::make_unique<BlurNode>(a, BlurMode::HighPass); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "sharpen", "Unsharp masking: input + amount * (input - its Gaussian blur).",
            {required_input("input", InputType::Any, "The value to sharpen."),
             number_field("radius", 0.005, 0, 1,
                          "The blur's standard deviation in uv units (volume units in 3D bakes)."),
             number_field("amount", 1, 0, 100, "How much of the detail is added back.")});
        t.create = [](const NodeArgs& a) { return std::make_unique<BlurNode>(a, BlurMode::Sharpen); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "directional_blur",
            "Motion blur: the mean of the input along a segment of the given length through each point, "
            "at the given angle (sampled bilinearly, about a sample per texel of the length; its cost "
            "grows with the length). In 3D bakes, along the segment in each slice.",
            {required_input("input", InputType::Any, "The value to blur."),
             number_field("angle", 0, -360, 360,
                          "The segment's direction in degrees: 0 along u, 90 along v."),
             number_field("length", 0.05, 0, 1,
                          "The segment's length in uv units (volume units in 3D bakes).")});
        t.create = [](const NodeArgs& a) { return std::make_unique<DirectionalBlurNode>(a); };
        r.add(std::move(t));
    }
    for (const bool dilate : {true, false}) {
        NodeType t = raster_type(
            dilate ? "dilate" : "erode",
            std::string(dilate ? "The maximum" : "The minimum") +
                " of the input over a disc (a ball in 3D bakes) of the given radius around each point: " +
                (dilate ? "grows" : "shrinks") + " bright shapes.",
            {required_input("input", InputType::Any, dilate ? "The value to dilate." : "The value to erode."),
             number_field("radius", 0.03, 0, 1,
                          "The element's radius in uv units (volume units in 3D bakes); its cost grows "
                          "with the radius in texels.")});
        t.create = [dilate](const NodeArgs& a) {
            return std::make_unique<MorphologyNode>(a, dilate ? Morphology::Dilate : Morphology::Erode);
        };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "edge_detect",
            "The edges of a mask: 1 within width/2 of the boundary between texels above and below "
            "`threshold` (the mask's dilation minus its erosion by a disc of radius width/2, at least a "
            "texel), 0 elsewhere; the disc gives round ends and corners.",
            {required_input("input", InputType::Float, "The mask: texels above `threshold` are inside."),
             number_field("width", 0.02, 0, 1, "The edge's width in uv units (volume units in 3D bakes)."),
             number_field("threshold", 0.5, -1e9, 1e9, "Values above it are inside the mask.")});
        t.fixed_output = InputType::Float;
        t.create = [](const NodeArgs& a) { return std::make_unique<MorphologyNode>(a, Morphology::Edges); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "distance_transform",
            "The distance from each point to the nearest texel of a mask (exact Euclidean distance "
            "transform, linear time), in uv units (volume units in 3D bakes), wrapping across the tile in a "
            "tileable graph. A global node: a region bake computes it over the whole domain.",
            {required_input("input", InputType::Float, "The mask: texels above `threshold` are set."),
             number_field("threshold", 0.5, -1e9, 1e9, "Values above it are inside the mask."),
             bool_field(
                 "signed", false,
                 "Inside the mask, minus the distance to the nearest texel outside it (else 0 there).")});
        t.fixed_output = InputType::Float;
        t.create = [](const NodeArgs& a) { return std::make_unique<DistanceTransformNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "auto_levels",
            "Stretches the input to [0, 1]: its minimum becomes 0 and its maximum 1 (per channel), or the "
            "values at the `low` and `high` quantiles, clamped. A global node: a region bake computes its "
            "input over the whole domain. A constant input gives 0.",
            {required_input("input", InputType::Any, "The value to stretch."),
             number_field("low", 0, 0, 1, "The quantile that becomes 0 (0: the minimum)."),
             number_field("high", 1, 0, 1, "The quantile that becomes 1 (1: the maximum).")});
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            if (a.number("low") >= a.number("high")) rep.error("high", "must be more than 'low'");
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<AutoLevelsNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "histogram_scan",
            "Thresholds the input at a quantile of its own histogram: `position` is about the fraction of "
            "the texels that come out white; `contrast` narrows the ramp from black to white, a width of "
            "(1 - contrast) times the input's range (1: a hard step). A global node.",
            {required_input("input", InputType::Float, "The value to scan."),
             number_field("position", 0.5, 0, 1, "The fraction of the texels above the threshold."),
             number_field("contrast", 0.5, 0, 1, "0: a ramp as wide as the input's range; 1: a step.")});
        t.fixed_output = InputType::Float;
        t.create = [](const NodeArgs& a) { return std::make_unique<HistogramScanNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t = raster_type(
            "histogram_range",
            "Maps the input's actual range [minimum, maximum] onto [position - range/2, position + range/2], "
            "clamped to [0, 1]. A global node.",
            {required_input("input", InputType::Float, "The value to remap."),
             number_field("range", 0.5, 0, 1, "The width of the result's range."),
             number_field("position", 0.5, 0, 1, "The centre of the result's range.")});
        t.fixed_output = InputType::Float;
        t.create = [](const NodeArgs& a) { return std::make_unique<HistogramRangeNode>(a); };
        r.add(std::move(t));
    }
}

}  // namespace texgraph
