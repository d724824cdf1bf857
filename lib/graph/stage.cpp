#include "graph/stage.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "noise/simd.hpp"
#include "parallel/parallel.hpp"

namespace texgraph {

namespace {

int wrap_index(int i, int n) {
    const int m = i % n;
    return m < 0 ? m + n : m;
}

/// Whether every extent of the box is a whole number of tiling periods (1).
bool whole_periods(const std::array<double, 6>& b) {
    for (int a = 0; a < 3; ++a) {
        const double e = b[a + 3] - b[a];
        if (!(e > 0.5) || std::fabs(e - std::round(e)) > 1e-9) return false;
    }
    return true;
}

}  // namespace

float StageGrid::block_texel() const {
    if (dims == 2) return 1.0f / static_cast<float>(std::min(size[0], size[1]));
    return static_cast<float>(std::max(texel_size(0), texel_size(1)));
}

float StageGrid::coordinate(int axis, int i) const {
    if (dims == 2) {
        if (axis == 2) return 0.0f;
        return (static_cast<float>(i) + 0.5f) / static_cast<float>(size[axis]);
    }
    return static_cast<float>(bounds[axis] + (static_cast<double>(i) + 0.5) / size[axis] *
                                                 (bounds[axis + 3] - bounds[axis]));
}

TexelBox normalise(const StageGrid& g, TexelBox b) {
    for (int a = 0; a < 3; ++a) {
        const int n = g.size[a];
        if (a >= g.dims) {
            b.lo[a] = 0;
            b.hi[a] = 1;
        } else if (!g.wrap) {
            b.lo[a] = std::max(b.lo[a], 0);
            b.hi[a] = std::min(b.hi[a], n);
        } else if (b.hi[a] - b.lo[a] >= n) {
            b.lo[a] = 0;
            b.hi[a] = n;
        }
    }
    return b;
}

TexelBox box_union(const TexelBox& a, const TexelBox& b) {
    if (a.empty()) return b;
    if (b.empty()) return a;
    TexelBox u;
    for (int k = 0; k < 3; ++k) {
        u.lo[k] = std::min(a.lo[k], b.lo[k]);
        u.hi[k] = std::max(a.hi[k], b.hi[k]);
    }
    return u;
}

TexelBox grow(const TexelBox& b, const std::array<int, 3>& by) {
    TexelBox g = b;
    for (int k = 0; k < 3; ++k) {
        g.lo[k] -= by[k];
        g.hi[k] += by[k];
    }
    return g;
}

StageBuffer::StageBuffer(const StageGrid& grid, const TexelBox& box, int channels)
    : m_grid(grid), m_box(box), m_channels(channels), m_data(box.count() * static_cast<size_t>(channels)) {
    parallel_fill(m_data.data(), m_data.size(), 0.0f);
}

int StageBuffer::offset(int a, int i) const {
    const int lo = m_box.lo[a], len = m_box.hi[a] - lo;
    if (a >= m_grid.dims) return 0;
    const int n = m_grid.size[a];
    int r;
    if (m_grid.wrap)
        r = wrap_index(i - lo, n);  // the representative of i at or after lo
    else
        r = std::clamp(i, 0, n - 1) - lo;
    return std::clamp(r, 0, len - 1);
}

void StageBuffer::sample(const Block& b, const Value& out) const {
    const int dims = m_grid.dims;
    const auto e = extent();
    const float* xyz[3] = {b.x, b.y, b.z};
    constexpr double kSnap = 1.0 / 64.0;
    for (size_t p = 0; p < b.n; ++p) {
        // Per axis: the texel below the point, the weight of the one above, their offsets.
        int o0[3] = {0, 0, 0}, o1[3] = {0, 0, 0};
        double f[3] = {0, 0, 0};
        for (int a = 0; a < dims; ++a) {
            const double s = (static_cast<double>(xyz[a][p]) - m_grid.bounds[a]) / m_grid.texel_size(a) - 0.5;
            double fl = std::floor(s);
            double w = s - fl;
            if (w < kSnap) {
                w = 0.0;
            } else if (w > 1.0 - kSnap) {
                w = 0.0;
                fl += 1.0;
            }
            const double lim = 1e9;  // far outside any grid: clamps the same way
            const int i = static_cast<int>(std::clamp(fl, -lim, lim));
            o0[a] = offset(a, i);
            o1[a] = w > 0.0 ? offset(a, i + 1) : o0[a];
            f[a] = w;
        }
        for (int c = 0; c < out.channels(); ++c) {
            const float* pl = plane(c < m_channels ? c : 0);
            auto at = [&](int i, int j, int k) {
                return static_cast<double>(pl[(static_cast<size_t>(k) * e[1] + j) * e[0] + i]);
            };
            auto along_x = [&](int j, int k) {
                const double v0 = at(o0[0], j, k);
                return f[0] > 0.0 ? v0 + f[0] * (at(o1[0], j, k) - v0) : v0;
            };
            auto along_y = [&](int k) {
                const double v0 = along_x(o0[1], k);
                return f[1] > 0.0 ? v0 + f[1] * (along_x(o1[1], k) - v0) : v0;
            };
            const double v0 = along_y(o0[2]);
            const double v = f[2] > 0.0 ? v0 + f[2] * (along_y(o1[2]) - v0) : v0;
            out.mutable_plane(c)[p] = static_cast<float>(v);
        }
    }
}

size_t RasterNode::scratch_bytes(const StageGrid&, const TexelBox& out, int channels) const {
    return out.count() * static_cast<size_t>(channels) * sizeof(float);
}

const StageBuffer* RasterNode::stage_buffer(EvalContext& ctx) const {
    const StageBuffer* buf = ctx.stages() ? ctx.stages()->buffer(m_index) : nullptr;
    if (!buf) {
        if (const StagePlan* plan = ctx.program().stage_plan())
            buf = plan->default_stages(ctx.program()).buffer(m_index);
    }
    return buf;
}

void RasterNode::eval(EvalContext& ctx, const Block& b, const Value& out) const {
    const StageBuffer* buf = stage_buffer(ctx);
    if (!buf) {
        for (int c = 0; c < out.channels(); ++c) std::fill_n(out.mutable_plane(c), b.n, 0.0f);
        return;
    }
    buf->sample(b, out);
}

const StageSet& StagePlan::default_stages(const Program& program) const {
    std::call_once(m_once, [&] { m_default = std::make_unique<StageSet>(stages_at(program, unbound_size)); });
    return *m_default;
}

StageSet StagePlan::stages_at(const Program& program, int size) const {
    const StageGrid grid = image_grid(program, size, size);
    std::vector<InputRef> sources;
    for (const Stage& s : stages) {
        InputRef r;
        r.node = s.node;
        r.type = program.nodes()[static_cast<size_t>(s.node)].output;
        sources.push_back(r);
    }
    const auto needs = plan_stages(program, grid, TexelBox::whole(grid), sources);
    // Serially: this may run inside another parallel loop's body.
    return prepare_stages(program, needs, 1);
}

StageGrid image_grid(const Program& program, int width, int height, float spacing) {
    StageGrid g;
    g.dims = 2;
    g.size = {width, height, 1};
    g.wrap = program.tileable();
    g.spacing = spacing;
    return g;
}

StageGrid volume_grid(const Program& program, int width, int height, int depth,
                      const std::array<double, 6>& bounds) {
    StageGrid g;
    g.dims = 3;
    g.size = {width, height, depth};
    g.bounds = bounds;
    g.wrap = program.tileable() && whole_periods(bounds);
    return g;
}

namespace {

/// The texels of `to` that bilinear samples at the texel centres of `box` of `from` read.
TexelBox map_box(const StageGrid& from, const TexelBox& box, const StageGrid& to) {
    if (from.size == to.size && from.bounds == to.bounds)
        return normalise(to, grow(box, {1, to.dims > 1 ? 1 : 0, to.dims > 2 ? 1 : 0}));
    TexelBox r;
    for (int a = 0; a < to.dims; ++a) {
        auto index = [&](int i) {
            const double c = from.bounds[a] + (i + 0.5) * from.texel_size(a);
            return (c - to.bounds[a]) / to.texel_size(a) - 0.5;
        };
        r.lo[a] = static_cast<int>(std::floor(index(box.lo[a]))) - 1;
        r.hi[a] = static_cast<int>(std::floor(index(box.hi[a] - 1))) + 3;
    }
    return normalise(to, r);
}

}  // namespace

std::vector<StageNeed> plan_stages(const Program& program, const StageGrid& grid, const TexelBox& box,
                                   const std::vector<InputRef>& sources) {
    const StagePlan* plan = program.stage_plan();
    if (!plan) return {};
    const auto& nodes = program.nodes();
    std::vector<int> stage_of(nodes.size(), -1);
    std::vector<StageGrid> grids(plan->stages.size());
    std::vector<TexelBox> need(plan->stages.size());
    for (size_t s = 0; s < plan->stages.size(); ++s) {
        stage_of[static_cast<size_t>(plan->stages[s].node)] = static_cast<int>(s);
        grids[s] = plan->stages[s].impl->stage_grid(grid);
    }
    // The texels of each stage that evaluating `src` at the texel centres of `b` of `g` reads.
    auto propagate = [&](const StageGrid& g, const TexelBox& b, const InputRef& src) {
        if (src.is_constant()) return;
        std::vector<uint8_t> seen(nodes.size(), 0);  // bit 0: reached at b, bit 1: anywhere
        std::function<void(int, bool)> visit = [&](int node, bool anywhere) {
            const uint8_t bit = anywhere ? 2 : 1;
            if (seen[static_cast<size_t>(node)] & bit) return;
            seen[static_cast<size_t>(node)] |= bit;
            const int s = stage_of[static_cast<size_t>(node)];
            if (s >= 0) {
                const StageGrid& sg = grids[static_cast<size_t>(s)];
                need[static_cast<size_t>(s)] = box_union(need[static_cast<size_t>(s)],
                                                         anywhere ? TexelBox::whole(sg) : map_box(g, b, sg));
                for (const InputRef& p : plan->stages[static_cast<size_t>(s)].impl->point_inputs())
                    if (!p.is_constant()) visit(p.node, true);
                return;
            }
            const bool next = anywhere || !plan->same_points[static_cast<size_t>(node)];
            for (int in : nodes[static_cast<size_t>(node)].inputs) visit(in, next);
        };
        visit(src.node, false);
    };
    for (const InputRef& src : sources) propagate(grid, box, src);

    std::vector<StageNeed> needs;
    for (size_t s = plan->stages.size(); s-- > 0;) {
        if (need[s].empty()) continue;
        const RasterNode& impl = *plan->stages[s].impl;
        const StageGrid& sg = grids[s];
        StageNeed n;
        n.node = plan->stages[s].node;
        n.grid = sg;
        n.out = normalise(sg, need[s]);
        const int nc = impl.buffer_channels(channel_count(nodes[static_cast<size_t>(n.node)].output));
        n.bytes = n.out.count() * static_cast<size_t>(nc) * sizeof(float) + impl.scratch_bytes(sg, n.out, nc);
        for (const InputRef& in : impl.raster_inputs()) {
            const TexelBox ib =
                impl.global() ? TexelBox::whole(sg) : normalise(sg, impl.input_box(sg, n.out));
            n.inputs.push_back(ib);
            n.bytes += ib.count() * static_cast<size_t>(channel_count(in.type)) * sizeof(float);
            propagate(sg, ib, in);
        }
        needs.push_back(std::move(n));
    }
    std::reverse(needs.begin(), needs.end());
    return needs;
}

size_t stage_memory(const std::vector<StageNeed>& needs) {
    // Every stage's inputs and scratch are counted as if they stayed with its result: a bound
    // that holds whatever order the stages free them in.
    size_t total = 0;
    for (const StageNeed& n : needs) total += n.bytes;
    return total;
}

std::optional<std::string> stage_memory_error(const Program& program, const std::vector<StageNeed>& needs,
                                              size_t limit, size_t other_bytes, const std::string& graph) {
    size_t total = other_bytes;
    for (const StageNeed& n : needs) {
        total += n.bytes;
        if (total <= limit) continue;
        const ProgramNode& pn = program.nodes()[static_cast<size_t>(n.node)];
        std::string box =
            std::to_string(n.out.hi[0] - n.out.lo[0]) + "x" + std::to_string(n.out.hi[1] - n.out.lo[1]);
        if (n.grid.dims == 3) box += "x" + std::to_string(n.out.hi[2] - n.out.lo[2]);
        return (pn.file.empty() ? graph : pn.file) + ":" + std::to_string(pn.loc.line) + ":" +
               std::to_string(pn.loc.column) + ": error: node '" + pn.id + "' (" + pn.type->name +
               "): its raster stage (a " + box + " buffer, its inputs and scratch) needs " +
               std::to_string((n.bytes + (1 << 20) - 1) >> 20) + " MiB, which brings the bake to about " +
               std::to_string(total >> 20) + " MiB, over the limit of " + std::to_string(limit >> 20) +
               " MiB: lower the node's \"resolution\", the bake's size or raise --max-memory";
    }
    return std::nullopt;
}

namespace {

struct InputThread {
    explicit InputThread(const Program& p, const StageSet* set) : ctx(p) { ctx.set_stages(set); }
    EvalContext ctx;
    alignas(64) float x[kMaxBlock];
    alignas(64) float y[kMaxBlock];
    alignas(64) float z[kMaxBlock];
};

/// `in` evaluated at the texel centres of `box` of `grid` (constants filled in).
StageBuffer bake_input(const Program& program, const StageSet& set, const StageGrid& grid,
                       const TexelBox& box, const InputRef& in) {
    const int nc = channel_count(in.type);
    StageBuffer buf(grid, box, nc);
    if (in.is_constant()) {
        for (int c = 0; c < nc; ++c)
            std::fill_n(buf.plane(c), buf.count(), in.constant[static_cast<size_t>(c)]);
        return buf;
    }
    const auto e = buf.extent();
    std::vector<float> xs(static_cast<size_t>(e[0]));
    for (int i = 0; i < e[0]; ++i) {
        const int t = grid.wrap ? wrap_index(box.lo[0] + i, grid.size[0]) : box.lo[0] + i;
        xs[static_cast<size_t>(i)] = grid.coordinate(0, t);
    }
    const float texel = grid.block_texel();
    parallel::ThreadLocal<std::unique_ptr<InputThread>> states(
        [&] { return std::make_unique<InputThread>(program, &set); });
    const size_t rows = static_cast<size_t>(e[1]) * static_cast<size_t>(e[2]);
    parallel::parallel_for_ranges(size_t{0}, rows, 1, [&](size_t rb, size_t re) {
        InputThread& s = *states.local();
        for (size_t r = rb; r != re; ++r) {
            const int j = box.lo[1] + static_cast<int>(r % static_cast<size_t>(e[1]));
            const int k = box.lo[2] + static_cast<int>(r / static_cast<size_t>(e[1]));
            const float yv = grid.coordinate(1, grid.wrap ? wrap_index(j, grid.size[1]) : j);
            const float zv =
                grid.coordinate(2, grid.wrap && grid.dims == 3 ? wrap_index(k, grid.size[2]) : k);
            for (int first = 0; first < e[0]; first += static_cast<int>(kMaxBlock)) {
                const size_t n = std::min(kMaxBlock, static_cast<size_t>(e[0] - first));
                const size_t padded = noise::pad_to_granule(n);
                std::copy_n(xs.data() + first, n, s.x);
                for (size_t q = n; q < padded; ++q) s.x[q] = s.x[n - 1];
                std::fill_n(s.y, padded, yv);
                std::fill_n(s.z, padded, zv);
                Block b = s.ctx.block(s.x, s.y, s.z, padded);
                b.z_const = true;
                b.z_value = zv;
                b.texel = texel;
                b.spacing = grid.spacing;
                const Value v = s.ctx.input(in, b);
                const size_t at = r * static_cast<size_t>(e[0]) + static_cast<size_t>(first);
                for (int c = 0; c < nc; ++c) std::copy_n(v.plane(c), n, buf.plane(c) + at);
            }
        }
    });
    return buf;
}

}  // namespace

StageSet prepare_stages(const Program& program, const std::vector<StageNeed>& needs, int threads) {
    StageSet set;
    if (needs.empty()) return set;
    set.buffers().resize(program.nodes().size());
    const StagePlan& plan = *program.stage_plan();
    parallel::Arena arena(threads);
    arena.execute([&] {
        for (const StageNeed& n : needs) {
            const RasterNode* impl = nullptr;
            for (const auto& s : plan.stages)
                if (s.node == n.node) impl = s.impl;
            std::vector<StageBuffer> inputs;
            inputs.reserve(n.inputs.size());
            for (size_t k = 0; k < n.inputs.size(); ++k)
                inputs.push_back(bake_input(program, set, n.grid, n.inputs[k], impl->raster_inputs()[k]));
            std::vector<const StageBuffer*> ptrs;
            for (const auto& b : inputs) ptrs.push_back(&b);
            auto out = std::make_unique<StageBuffer>(
                n.grid, n.out,
                impl->buffer_channels(channel_count(program.nodes()[static_cast<size_t>(n.node)].output)));
            impl->run(ptrs, *out);
            set.buffers()[static_cast<size_t>(n.node)] = std::move(out);
        }
    });
    return set;
}

}  // namespace texgraph
