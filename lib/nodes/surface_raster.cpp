// The raster mode of normal_from_height, curvature and ambient_occlusion (`"mode": "raster"`):
// the height is baked once into a buffer over the bake's domain (a raster stage,
// graph/stage.hpp) and each sample of the kernels (surface_kernels.hpp) reads it, a row of
// texels at a time. A sample at a whole number of texels from the texel (the default step of
// one texel) is that texel's value exactly, so the results are those of the procedural mode
// up to the rounding of the points the height is evaluated at; other samples (an
// ambient-occlusion ray, a `distance` that is not a whole number of texels) are interpolated
// bilinearly. The region of a region or slab bake is grown by the farthest sample.

#include <algorithm>
#include <cmath>
#include <vector>

#include "graph/stage.hpp"
#include "nodes/surface_kernels.hpp"
#include "parallel/parallel.hpp"

namespace texgraph::surface {

namespace {

/// Row buffers, reused: a Row takes one and gives it back when it goes.
struct RowPool {
    explicit RowPool(size_t n) : n(n) { free.reserve(64); }
    size_t n;
    std::vector<std::vector<float>> free;
};

class Row {
public:
    explicit Row(RowPool& pool) : m_pool(&pool) {
        if (pool.free.empty()) {
            m_v.resize(pool.n);
        } else {
            m_v = std::move(pool.free.back());
            pool.free.pop_back();
        }
    }
    Row(Row&& o) noexcept : m_pool(o.m_pool), m_v(std::move(o.m_v)) { o.m_pool = nullptr; }
    Row(const Row&) = delete;
    Row& operator=(const Row&) = delete;
    Row& operator=(Row&&) = delete;
    ~Row() {
        if (m_pool && m_pool->free.size() < m_pool->free.capacity()) m_pool->free.push_back(std::move(m_v));
    }
    const float* plane(int) const { return m_v.data(); }
    float* data() { return m_v.data(); }

private:
    RowPool* m_pool;
    std::vector<float> m_v;
};

/// A displacement in texels, split into whole texels and a fraction; a fraction within
/// 1/64 of a texel of a whole number snaps to it (as StageBuffer::sample does).
struct Split {
    int whole;
    float frac;
};

Split split(double t) {
    constexpr double kSnap = 1.0 / 64.0;
    double f = std::floor(t);
    double w = t - f;
    if (w < kSnap) {
        w = 0.0;
    } else if (w > 1.0 - kSnap) {
        w = 0.0;
        f += 1.0;
    }
    return {static_cast<int>(f), static_cast<float>(w)};
}

/// dst[i] = the texel at absolute x index base + i of a row of `in` (`row`: its first texel),
/// for i in [0, count): a copy where the indices are inside the buffer's box, wrapped or
/// clamped (StageBuffer::offset) at its ends.
void gather(const StageBuffer& in, const float* row, int base, size_t count, float* dst) {
    const int lo = in.box().lo[0], hi = in.box().hi[0];
    const size_t head = static_cast<size_t>(std::clamp(lo - base, 0, static_cast<int>(count)));
    const size_t tail =
        static_cast<size_t>(std::clamp(hi - base, static_cast<int>(head), static_cast<int>(count)));
    for (size_t i = 0; i < head; ++i) dst[i] = row[in.offset(0, base + static_cast<int>(i))];
    std::copy(row + (base + static_cast<int>(head) - lo), row + (base + static_cast<int>(tail) - lo),
              dst + head);
    for (size_t i = tail; i < count; ++i) dst[i] = row[in.offset(0, base + static_cast<int>(i))];
}

class RasterSurfaceNode final : public RasterNode {
public:
    RasterSurfaceNode(const NodeArgs& a, Kind kind)
        : RasterNode({a.input("input")}),
          m_kind(kind),
          m_normal(kind == Kind::Normal ? std::make_unique<NormalSettings>(a) : nullptr),
          m_occlusion(kind == Kind::Occlusion ? std::make_unique<OcclusionSettings>(a) : nullptr),
          m_strength(static_cast<float>(a.number("strength"))),
          m_distance(kind == Kind::Occlusion ? 0.0f : static_cast<float>(a.number("distance"))) {}

    TexelBox input_box(const StageGrid& g, const TexelBox& out) const override {
        const double reach = m_kind == Kind::Occlusion ? m_occlusion->radius : step(g);
        return grow(out, {static_cast<int>(std::ceil(reach / g.texel_size(0))) + 1,
                          static_cast<int>(std::ceil(reach / g.texel_size(1))) + 1, 0});
    }

    size_t scratch_bytes(const StageGrid&, const TexelBox& out, int) const override {
        // Per thread, about a dozen rows.
        return static_cast<size_t>(out.hi[0] - out.lo[0]) * sizeof(float) * 12 *
               static_cast<size_t>(std::max(1, parallel::max_concurrency()));
    }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        const StageGrid& g = out.grid();
        const auto e = out.extent();
        const size_t n = static_cast<size_t>(e[0]);
        const double tx = 1.0 / g.texel_size(0), ty = 1.0 / g.texel_size(1);
        const float d = step(g);
        const size_t rows = static_cast<size_t>(e[1]) * e[2];
        parallel::parallel_for_ranges(size_t{0}, rows, 4, [&](size_t rb, size_t re) {
            RowPool pool(n);
            std::vector<float> s0(n), s1(n), s2(n), a(n + 1), b(n + 1);
            for (size_t r = rb; r != re; ++r) {
                const int j = out.box().lo[1] + static_cast<int>(r % e[1]);
                const int k = out.box().lo[2] + static_cast<int>(r / e[1]);
                const int x0 = out.box().lo[0];
                // The height at the row's texels moved by (dx, dy) domain units.
                auto at = [&](float dx, float dy) {
                    Row row(pool);
                    float* dst = row.data();
                    const Split sx = split(dx * tx), sy = split(dy * ty);
                    const size_t taps = sx.frac > 0.0f ? n + 1 : n;
                    const int base = x0 + sx.whole;
                    gather(in, row_of(in, j + sy.whole, k), base, taps, a.data());
                    if (sy.frac > 0.0f) {
                        gather(in, row_of(in, j + sy.whole + 1, k), base, taps, b.data());
                        for (size_t i = 0; i < taps; ++i) a[i] += sy.frac * (b[i] - a[i]);
                    }
                    if (sx.frac > 0.0f)
                        for (size_t i = 0; i < n; ++i) dst[i] = a[i] + sx.frac * (a[i + 1] - a[i]);
                    else
                        std::copy_n(a.data(), n, dst);
                    return row;
                };
                const size_t at_row = r * n;
                switch (m_kind) {
                    case Kind::Normal:
                        m_normal->slopes(at, n, d, s0.data(), s1.data());
                        encode_normal(s0.data(), s1.data(), n, out.plane(0) + at_row, out.plane(1) + at_row,
                                      out.plane(2) + at_row);
                        break;
                    case Kind::Curvature:
                        curvature(at, n, d, m_strength, out.plane(0) + at_row);
                        break;
                    case Kind::Occlusion:
                        m_occlusion->run(at, n, out.plane(0) + at_row, s0.data(), s1.data(), s2.data());
                        break;
                }
            }
        });
    }

private:
    /// The first texel of the buffer's row at absolute indices (j, k).
    static const float* row_of(const StageBuffer& in, int j, int k) {
        const auto e = in.extent();
        return in.plane(0) + (static_cast<size_t>(in.offset(2, k)) * e[1] + in.offset(1, j)) * e[0];
    }

    /// The finite-difference step: `distance`, else one texel (as a bake's blocks give it).
    float step(const StageGrid& g) const { return m_distance > 0.0f ? m_distance : g.block_texel(); }

    Kind m_kind;
    std::unique_ptr<NormalSettings> m_normal;
    std::unique_ptr<OcclusionSettings> m_occlusion;
    float m_strength;
    float m_distance;
};

}  // namespace

std::unique_ptr<NodeImpl> make_raster(const NodeArgs& a, Kind kind) {
    return std::make_unique<RasterSurfaceNode>(a, kind);
}

}  // namespace texgraph::surface
