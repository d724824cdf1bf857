// Bombing family: stamps dropped at random on a grid of cells (texture bombing, after
// Glanville, GPU Gems ch. 20, and Substance's Tile Sampler).
//
// The domain is cut into cells (`cells` per unit). Each cell holds up to `instances` bomb
// slots; each slot drops a bomb with probability `density`, at a random position within
// `jitter` of the cell centre, with a random rotation, scale, value and tint. Everything a
// bomb is comes from a hash of (wrapped cell, instance, seed), so the pattern is a pure
// function of the point. A bomb covers the unit square of its local coordinates: local
// (0.5, 0.5) is its centre and a local unit is `scale` cells.
//
// Evaluation works on blocks cut into runs of points in one cell. With a stamp to evaluate,
// or a `max` or `add` blend, it goes slot by slot: for a neighbour-cell offset and an
// instance, every point computes its local coordinates in that neighbour's bomb, the points
// inside the bomb's unit square are compacted into one derived block, the stamp input is
// evaluated once for them, and their fragments are composited (for `topmost`, into per-point
// fragment lists). A `topmost` blend without a stamp to evaluate goes run by run instead:
// the bombs of every slot that can cover the run, in stacking order, are composited by one
// vector kernel (noise::bomb_topmost), with the same bits.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "graph/parameters.hpp"
#include "nodes/lattice.hpp"
#include "nodes/luminance.hpp"
#include "nodes/nodes.hpp"
#include "noise/bomb.hpp"
#include "noise/hash.hpp"
#include "noise/perlin.hpp"

namespace texgraph {

namespace {

enum class Shape { Disc, Square, Ellipse, Input };
enum class Blend { Topmost, Max, Add };
enum class Priority { Random, Value };
enum class Output { Value, Mask, Random, Id };

/// The stamp's domain period: its local coordinates are not tileable, but a stamp that is
/// a lattice noise builds its tables for an announced period. With `stamp_offset` the bombs
/// read the stamp at whole-number offsets in [0, kStampPeriod), which this period keeps
/// distinct.
constexpr double kStampPeriod = 16.0;
/// The grid repeats every kUntiledCells cells when the graph is not tileable (ids and hashes
/// need a finite index; 4096 cells are at least 16 units at the largest `cells`).
constexpr int64_t kUntiledCells = 4096;
/// Fragments kept per point for `topmost`: the highest-priority ones (down to the first
/// opaque one). Deeper layers of semi-transparent bombs are dropped.
constexpr int kMaxFragments = noise::kBombMaxFragments;
/// The most bombs a block's table holds (a compact block of a bake needs a few dozen).
constexpr int64_t kMaxTable = 4096;

/// c modulo w, in [0, w).
inline int64_t wrapped(int64_t c, int64_t w) {
    const int64_t r = c % w;
    return r < 0 ? r + w : r;
}

struct BombParams {
    double cells = 8.0;
    int instances = 1;
    double density = 1.0, jitter = 1.0;
    double rotation_min = 0.0, rotation_max = 0.0;
    double scale_min = 1.0, scale_max = 1.0;
    float value_variation = 0.0f, color_variation = 0.0f;
    Shape shape = Shape::Disc;
    float softness = 0.0f, aspect = 1.0f;
    Priority priority = Priority::Random;
    Blend blend = Blend::Topmost;
    Output output = Output::Value;
    bool volume = false;
    bool stamp_offset = false;
    bool tileable = true;
    uint64_t seed = 0;
    InputRef stamp;
};

BombParams bomb_params(const NodeArgs& a) {
    BombParams p;
    p.tileable = a.tileable;
    p.cells = a.tileable ? tiling_count(a.number("cells")) : a.number("cells");
    p.instances = a.integer("instances");
    p.density = a.number("density");
    p.jitter = a.number("jitter");
    p.rotation_min = a.number("rotation_min");
    p.rotation_max = a.number("rotation_max");
    p.scale_min = a.number("scale_min");
    p.scale_max = a.number("scale_max");
    p.value_variation = static_cast<float>(a.number("value_variation"));
    p.color_variation = static_cast<float>(a.number("color_variation"));
    const std::string& shape = a.choice("shape");
    p.shape = shape == "disc"      ? Shape::Disc
              : shape == "square"  ? Shape::Square
              : shape == "ellipse" ? Shape::Ellipse
                                   : Shape::Input;
    p.softness = static_cast<float>(a.number("softness"));
    p.aspect = static_cast<float>(a.number("aspect"));
    p.priority = a.choice("priority") == "value" ? Priority::Value : Priority::Random;
    const std::string& blend = a.choice("blend");
    p.blend = blend == "max" ? Blend::Max : blend == "add" ? Blend::Add : Blend::Topmost;
    const std::string& out = a.choice("output");
    p.output = out == "mask"     ? Output::Mask
               : out == "random" ? Output::Random
               : out == "id"     ? Output::Id
                                 : Output::Value;
    p.volume = a.choice("domain") == "volume";
    p.stamp_offset = a.flag("stamp_offset");
    p.seed = static_cast<uint64_t>(a.integer("seed"));
    p.stamp = a.input("stamp");
    return p;
}

/// How many neighbour cells each way a point must visit so that no bomb that covers it is
/// missed. A bomb of cell c has its centre at c + 0.5 + jitter * (u - 0.5), u in [0, 1), so
/// within jitter / 2 of the cell centre on each axis. Its unit square, `scale` cells wide
/// and rotated by theta about z, reaches scale / 2 * (|cos| + |sin|) <= scale * sqrt(2) / 2
/// from its centre along x or y (the diagonal of the turned square; scale / 2 when every
/// bomb turns by the same quarter turns, and along z, which bombs do not turn about). A
/// point of cell p, anywhere in [p, p + 1), is at least |d| - 0.5 - jitter / 2 from the
/// centre of cell p + d's bomb along that axis, so that bomb can cover it only if
/// |d| <= 0.5 + jitter / 2 + reach: d runs over [-D, D], D the floor of that bound.
///
/// This bounds the work per point: with scale_max <= 4 and 16 instances, at most 7^2 * 16
/// = 784 slots in the plane and 7^3 * 16 = 5488 in a volume, most of them rejected per run
/// of points by a box test.
struct Reach {
    int xy = 1, z = 0;
};

Reach neighbour_reach(const BombParams& p) {
    const bool turns = !(p.rotation_min == p.rotation_max && std::fmod(p.rotation_min, 90.0) == 0.0);
    const double half = 0.5 * p.scale_max;
    const double reach_xy = turns ? half * std::sqrt(2.0) : half;
    Reach r;
    r.xy = static_cast<int>(std::floor(0.5 + 0.5 * p.jitter + reach_xy));
    r.z = p.volume ? static_cast<int>(std::floor(0.5 + 0.5 * p.jitter + half)) : 0;
    return r;
}

/// A random float in [0, 1) with 24 bits (exact in float).
inline float unit24(uint64_t bits) { return static_cast<float>(bits >> 40) * (1.0f / 16777216.0f); }

/// One bomb, as its slot (wrapped cell, instance) and the seed decide.
struct Bomb {
    bool present = false;
    float cx = 0, cy = 0, cz = 0;                             // centre, in cell units from the cell's corner
    float m00 = 1, m01 = 0, m10 = 0, m11 = 1, inv_scale = 1;  // offset (cells) -> local
    float ex = 0, ey = 0, ez = 0;  // half extents of its axis-aligned box, in cells
    float rx = 0, ry = 0;          // those of its shape's box (<= ex, ey), with room for rounding
    float ox = 0, oy = 0, oz = 0;  // stamp offset
    float value = 0;               // per-bomb random, [0, 1)
    float gain[3] = {1, 1, 1};     // value and colour variation
    float id = 0;
    uint64_t key = 0;  // priority: larger is on top
};

class BombNode final : public NodeImpl {
public:
    explicit BombNode(const BombParams& p) : m_p(p), m_reach(neighbour_reach(p)) {
        static std::atomic<uint64_t> next_uid{1};
        m_uid = next_uid++;
        m_needs_stamp = !p.stamp.is_constant() && (p.output == Output::Value || p.shape == Shape::Input);
        m_stack = p.blend == Blend::Topmost && !m_needs_stamp;
        const int dz_max = p.volume ? m_reach.z : 0;
        for (int dz = -dz_max; dz <= dz_max; ++dz)
            for (int dy = -m_reach.xy; dy <= m_reach.xy; ++dy)
                for (int dx = -m_reach.xy; dx <= m_reach.xy; ++dx)
                    for (int inst = 0; inst < p.instances; ++inst)
                        m_slot_offsets.push_back(
                            {static_cast<float>(dx), static_cast<float>(dy), static_cast<float>(dz)});
        m_stamp_stretch = static_cast<float>(p.cells / p.scale_min);
        m_shape.shape = p.shape == Shape::Disc      ? noise::BombShape::Disc
                        : p.shape == Shape::Ellipse ? noise::BombShape::Ellipse
                                                    : noise::BombShape::Square;  // `input` fills the square
        m_shape.aspect = p.aspect;
        m_shape.softness = p.softness;
        m_shape.volume = p.volume;
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const size_t n = b.n;
        if (n == 0) return;  // no runs, no cells to span
        const ScratchLease lease{acquire()};
        Scratch& s = *lease.s;
        const bool volume = m_p.volume;
        // Cells across the domain period: the grid wraps with it so that the texture tiles.
        int64_t wrap[3];
        for (int k = 0; k < 3; ++k)
            wrap[k] =
                m_p.tileable ? std::max<int64_t>(1, std::llround(m_p.cells * b.period[k])) : kUntiledCells;
        // Each point's cell (whole numbers, as floats) and its place in it.
        const float cells = static_cast<float>(m_p.cells);
        noise::bomb_grid(cells, b.x, n, s.fx.data(), s.gx.data());
        noise::bomb_grid(cells, b.y, n, s.fy.data(), s.gy.data());
        if (volume && b.z_const) {
            noise::bomb_grid_reference(cells, &b.z_value, 1, &s.fz[0], &s.gz[0]);
            std::fill_n(s.fz.begin() + 1, n - 1, s.fz[0]);
            std::fill_n(s.gz.begin() + 1, n - 1, s.gz[0]);
        } else if (volume) {
            noise::bomb_grid(cells, b.z, n, s.fz.data(), s.gz.data());
        } else {
            std::fill_n(s.fz.begin(), n, 0.5f);
            std::fill_n(s.gz.begin(), n, 0.0f);
        }
        // Runs of consecutive points in one cell (a bake's rows hold many): a run meets one
        // bomb per slot, and skips the slot when that bomb's box misses the run's box.
        const size_t run_count = noise::bomb_runs(s.gx.data(), s.gy.data(), s.gz.data(), n, s.starts.data());
        s.runs.resize(run_count);
        for (size_t k = 0; k < run_count; ++k) {
            Run& r = s.runs[k];
            const size_t i = s.starts[k];
            r.begin = i;
            r.end = k + 1 < run_count ? s.starts[k + 1] : n;
            r.ci = static_cast<int64_t>(s.gx[i]);
            r.cj = static_cast<int64_t>(s.gy[i]);
            r.ck = static_cast<int64_t>(s.gz[i]);
        }
        int64_t lo[3] = {s.runs[0].ci, s.runs[0].cj, s.runs[0].ck}, hi[3] = {lo[0], lo[1], lo[2]};
        for (Run& r : s.runs) {
            const size_t m = r.end - r.begin;
            noise::bomb_range(&s.fx[r.begin], m, r.x0, r.x1);
            noise::bomb_range(&s.fy[r.begin], m, r.y0, r.y1);
            noise::bomb_range(&s.fz[r.begin], m, r.z0, r.z1);
            const int64_t c[3] = {r.ci, r.cj, r.ck};
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], c[k]);
                hi[k] = std::max(hi[k], c[k]);
            }
        }
        // The bombs of every cell the block's points can see, in one table, when the block is
        // compact (as bakes make them): a slot finds a run's bomb at a fixed offset from the
        // run's own entry. Scattered blocks make each bomb when they meet it.
        const int dz_max = volume ? m_reach.z : 0;
        const int64_t span[3] = {hi[0] - lo[0] + 1 + 2 * m_reach.xy, hi[1] - lo[1] + 1 + 2 * m_reach.xy,
                                 hi[2] - lo[2] + 1 + 2 * dz_max};
        const bool dense = span[0] <= kMaxTable && span[1] <= kMaxTable && span[2] <= kMaxTable &&
                           span[0] * span[1] * span[2] * m_p.instances <= kMaxTable;
        // Consecutive blocks of a bake mostly see the same cells: the table is kept while
        // they do.
        const int64_t table_key[9] = {lo[0],   lo[1],   lo[2],   span[0], span[1],
                                      span[2], wrap[0], wrap[1], wrap[2]};
        if (dense && (s.table_node != m_uid || !std::equal(table_key, table_key + 9, s.table_key))) {
            s.table.clear();
            s.table_node = m_uid;
            std::copy_n(table_key, 9, s.table_key);
            for (int64_t c = 0; c < span[2]; ++c)
                for (int64_t bb = 0; bb < span[1]; ++bb)
                    for (int64_t a = 0; a < span[0]; ++a)
                        for (int inst = 0; inst < m_p.instances; ++inst)
                            s.table.push_back(make_bomb(wrapped(lo[0] - m_reach.xy + a, wrap[0]),
                                                        wrapped(lo[1] - m_reach.xy + bb, wrap[1]),
                                                        volume ? wrapped(lo[2] - dz_max + c, wrap[2]) : 0,
                                                        wrap, inst));
            s.boxes.clear();
            const float none = -std::numeric_limits<float>::infinity();
            for (const Bomb& bomb : s.table)
                s.boxes.push_back(bomb.present
                                      ? Scratch::Box{bomb.cx, bomb.cy, bomb.cz, bomb.rx, bomb.ry, bomb.ez}
                                      : Scratch::Box{0, 0, 0, none, none, none});
            s.templates.clear();  // eval_stack makes them when it needs them
        }
        if (dense)
            for (Run& r : s.runs)
                r.base =
                    (((r.ck - lo[2]) * span[1] + (r.cj - lo[1])) * span[0] + (r.ci - lo[0])) * m_p.instances;
        if (m_stack) {
            eval_stack(ctx, b, s, wrap, dense ? span : nullptr, out);
            return;
        }

        std::fill_n(s.best.begin(), n, uint64_t{0});
        std::fill_n(s.front_value.begin(), n, 0.0f);
        std::fill_n(s.front_id.begin(), n, 0.0f);
        std::fill_n(s.count.begin(), n, 0);
        std::fill_n(s.mask.begin(), n, 0.0f);
        const int channels = out.channels();
        for (int c = 0; c < channels; ++c) std::fill_n(out.mutable_plane(c), n, 0.0f);
        for (int dz = -dz_max; dz <= dz_max; ++dz)
            for (int dy = -m_reach.xy; dy <= m_reach.xy; ++dy)
                for (int dx = -m_reach.xy; dx <= m_reach.xy; ++dx)
                    for (int inst = 0; inst < m_p.instances; ++inst) {
                        const int64_t offset =
                            (((dz + dz_max) * span[1] + (dy + m_reach.xy)) * span[0] + (dx + m_reach.xy)) *
                                m_p.instances +
                            inst;
                        visit_slot(ctx, b, s, wrap, dx, dy, dz, inst, dense ? offset : -1, out);
                    }

        finish(s, n, out);
    }

private:
    struct Run {
        size_t begin, end;
        int64_t ci, cj, ck;            // the run's cell
        int64_t base;                  // the run's cell's first entry in the table
        float x0, x1, y0, y1, z0, z1;  // bounds of the points in the cell, in cell units
    };

    /// The compacted points [begin, end) that one bomb covers.
    struct Segment {
        size_t begin, end;
        const Bomb* bomb;
    };

    struct Scratch {
        std::vector<Run> runs;
        std::vector<float> fx, fy, fz, lx, ly, lz, mask, front_value, front_id;
        std::vector<float> gx, gy, gz;  // each point's cell
        std::vector<uint32_t> starts;   // of the runs
        std::vector<uint64_t> best;
        std::vector<int> count;
        std::vector<int32_t> sel;
        std::vector<float> alpha;
        std::vector<Segment> segments;
        std::vector<Bomb> bombs, table;
        uint64_t table_node = 0;  // the node whose bombs `table` holds (0: none), and for which cells
        int64_t table_key[9] = {};
        // The box test's part of each bomb of `table`, with its shape's box (an absent bomb's
        // box is empty).
        struct Box {
            float cx, cy, cz, ex, ey, ez;
        };
        std::vector<Box> boxes;
        // One run's stack (eval_stack): the bombs that may cover it, then in stacking order.
        struct StackEntry {
            uint64_t key;
            int64_t slot;
            size_t bomb;       // in `table`, or in `bombs` for scattered blocks
            float bx, by, bz;  // its centre in the run's cell units
        };
        std::vector<StackEntry> stack;
        struct Hit {
            uint32_t slot, bomb;
        };
        std::vector<Hit> hits;  // the slots whose box meets the run's, and their bombs in `table`
        std::vector<noise::BombLayer> sorted;
        std::vector<noise::BombLayer> templates;  // per bomb of `table`: its layer, centre aside
        // Topmost fragments, kMaxFragments per point, sorted by key (front first).
        std::vector<uint64_t> frag_key;
        std::vector<float> frag_a, frag_c;  // frag_c: 3 per fragment
        bool in_use = false;
    };

    /// Per-thread scratch, one per nesting level (a stamp may itself contain a bomb node),
    /// held for one eval() call.
    struct ScratchLease {
        Scratch* s;
        ~ScratchLease() { s->in_use = false; }
    };

    static Scratch* acquire() {
        thread_local std::vector<std::unique_ptr<Scratch>> pool;
        for (auto& s : pool)
            if (!s->in_use) {
                s->in_use = true;
                return s.get();
            }
        pool.push_back(std::make_unique<Scratch>());
        pool.back()->in_use = true;
        auto& s = *pool.back();
        // The kernels' inputs and outputs (noise/bomb.hpp) need slack past the block.
        for (auto* v : {&s.fx, &s.fy, &s.fz, &s.gx, &s.gy, &s.gz, &s.lx, &s.ly, &s.lz, &s.alpha})
            v->resize(kMaxBlock + noise::kBombSlack);
        for (auto* v : {&s.mask, &s.front_value, &s.front_id}) v->resize(kMaxBlock);
        s.best.resize(kMaxBlock);
        s.count.resize(kMaxBlock);
        s.sel.resize(kMaxBlock + noise::kBombSlack);
        s.starts.resize(kMaxBlock + noise::kBombSlack);
        s.segments.reserve(kMaxBlock);
        s.runs.reserve(kMaxBlock);
        s.bombs.reserve(kMaxBlock);  // at most one per point: pointers into it stay valid
        s.table.reserve(kMaxTable);
        s.stack.reserve(kMaxTable);
        s.sorted.reserve(kMaxTable);
        s.frag_key.resize(kMaxBlock * kMaxFragments);
        s.frag_a.resize(kMaxBlock * kMaxFragments);
        s.frag_c.resize(3 * kMaxBlock * kMaxFragments);
        return &s;
    }

    Bomb make_bomb(int64_t wx, int64_t wy, int64_t wz, const int64_t* wrap, int inst) const {
        const uint64_t index =
            static_cast<uint64_t>(wx) +
            static_cast<uint64_t>(wrap[0]) *
                (static_cast<uint64_t>(wy) + static_cast<uint64_t>(wrap[1]) * static_cast<uint64_t>(wz));
        const uint64_t id = 1 + static_cast<uint64_t>(inst) + static_cast<uint64_t>(m_p.instances) * index;
        noise::SplitMix64 rng(noise::mix64(id ^ noise::mix64(m_p.seed + 0x5bd1e995ull)));
        Bomb bomb;
        bomb.present = unit24(rng.next()) < m_p.density;
        if (!bomb.present) return bomb;
        const float j = static_cast<float>(m_p.jitter);
        bomb.cx = 0.5f + j * (unit24(rng.next()) - 0.5f);
        bomb.cy = 0.5f + j * (unit24(rng.next()) - 0.5f);
        const float jz = unit24(rng.next());
        bomb.cz = m_p.volume ? 0.5f + j * (jz - 0.5f) : 0.5f;
        const double t = unit24(rng.next());
        const double deg = m_p.rotation_min + (m_p.rotation_max - m_p.rotation_min) * t;
        const double scale = m_p.scale_min + (m_p.scale_max - m_p.scale_min) * unit24(rng.next());
        const double r = deg * M_PI / 180.0;
        double c = std::cos(r), sn = std::sin(r);
        if (std::fmod(deg, 90.0) == 0.0) {  // exact quarter turns keep square bombs square
            c = std::round(c);
            sn = std::round(sn);
        }
        const double inv = 1.0 / scale;
        // local = R(-theta) * offset / scale + 0.5
        bomb.m00 = static_cast<float>(c * inv);
        bomb.m01 = static_cast<float>(sn * inv);
        bomb.m10 = static_cast<float>(-sn * inv);
        bomb.m11 = static_cast<float>(c * inv);
        bomb.inv_scale = static_cast<float>(inv);
        // A little over the exact box, so that rounding never cuts the edge.
        bomb.ex = bomb.ey =
            static_cast<float>(0.5 * scale * (std::fabs(c) + std::fabs(sn)) * (1 + 1e-5) + 1e-6);
        bomb.ez = static_cast<float>(0.5 * scale * (1 + 1e-5) + 1e-6);
        // A disc or an ellipse covers no point of its square outside its own box: u = R(theta)
        // (cos phi, aspect sin phi) in the offset's units of scale / 2. Rounding moves local
        // coordinates by about 1e-6 of the bomb; the room left is a thousand times that.
        bomb.rx = bomb.ex;
        bomb.ry = bomb.ey;
        if (m_p.shape == Shape::Disc || m_p.shape == Shape::Ellipse) {
            const double a = m_p.shape == Shape::Disc ? 1.0 : static_cast<double>(m_p.aspect);
            const double hx = 0.5 * scale * std::sqrt(c * c + a * a * sn * sn);
            const double hy = 0.5 * scale * std::sqrt(sn * sn + a * a * c * c);
            bomb.rx = std::min(bomb.ex, static_cast<float>(hx * (1 + 1e-3) + 1e-4));
            bomb.ry = std::min(bomb.ey, static_cast<float>(hy * (1 + 1e-3) + 1e-4));
        }
        const uint64_t vbits = rng.next();
        bomb.value = unit24(vbits);
        const float v = 1.0f - m_p.value_variation * (1.0f - bomb.value);
        for (float& g : bomb.gain) g = v * (1.0f - m_p.color_variation * (1.0f - unit24(rng.next())));
        const uint64_t order = m_p.priority == Priority::Value ? (vbits >> 40) : (rng.next() >> 40);
        bomb.key = (order << 32) | (id & 0xffffffffull);  // the id breaks ties: a strict order
        bomb.id = static_cast<float>(id);
        if (m_p.stamp_offset) {
            const auto whole = [&] { return static_cast<float>(rng.next() >> 60); };  // [0, 16)
            bomb.ox = whole();
            bomb.oy = whole();
            bomb.oz = m_p.volume ? whole() : 0.0f;
        }
        return bomb;
    }

    /// The topmost blend when no stamp is evaluated: per run, the bombs of every slot that
    /// can cover it (a box test with each shape's own box), in stacking order, are composited
    /// by one kernel (noise::bomb_topmost). The order is the one insert_fragment builds: key
    /// first, then the later slot in front (equal keys are one bomb met through several
    /// wrapped slots). `span` is the dense table's, or null to make bombs as they come.
    void eval_stack(EvalContext& ctx, const Block& b, Scratch& s, const int64_t* wrap, const int64_t* span,
                    const Value& out) const {
        const bool volume = m_p.volume;
        const int dz_max = volume ? m_reach.z : 0;
        // A constant stamp: its value paints (and for `input` shapes scales the coverage).
        const Value stamp = m_p.stamp.is_constant() ? ctx.input(m_p.stamp, b) : Value{};
        const bool has_stamp = stamp.valid();
        noise::BombStackParams params;
        params.shape = m_shape;
        if (m_p.shape == Shape::Input && has_stamp) {
            const float lum = stamp.channels() == 3
                                  ? luminance(stamp.plane(0)[0], stamp.plane(1)[0], stamp.plane(2)[0])
                                  : stamp.plane(0)[0];
            params.scaled = true;
            params.scale = std::clamp(lum, 0.0f, 1.0f);
        }
        int channels = 0;
        float* planes[3] = {nullptr, nullptr, nullptr};
        float* front_value = nullptr;
        float* front_id = nullptr;
        switch (m_p.output) {
            case Output::Value:
                channels = out.channels();
                break;
            case Output::Mask:
                channels = 1;
                break;
            case Output::Random:
                front_value = out.mutable_plane(0);
                break;
            case Output::Id:
                front_id = out.mutable_plane(0);
                break;
        }
        for (int c = 0; c < channels; ++c) planes[c] = out.mutable_plane(c);
        // A bomb's layer, but for its centre (which depends on the slot that meets it).
        const auto make_layer = [&](const Bomb& bomb) {
            noise::BombLayer layer;
            layer.frame = {0, 0, 0, bomb.m00, bomb.m01, bomb.m10, bomb.m11, bomb.inv_scale, volume};
            for (int c = 0; c < channels; ++c)
                layer.colour[c] =
                    m_p.output == Output::Mask ? 1.0f : (has_stamp ? stamp.plane(c)[0] : 1.0f) * bomb.gain[c];
            layer.value = bomb.value;
            layer.id = bomb.id;
            layer.front = bomb.key > 0;
            return layer;
        };
        if (span && s.templates.empty())
            for (const Bomb& bomb : s.table) s.templates.push_back(make_layer(bomb));
        const int64_t row = (2 * m_reach.xy + 1) * m_p.instances;  // slots of one (dz, dy)
        const size_t slots = static_cast<size_t>(row * (2 * m_reach.xy + 1) * (2 * dz_max + 1));
        if (s.stack.size() < slots) s.stack.resize(slots);
        if (s.hits.size() < slots) s.hits.resize(slots);
        for (const Run& r : s.runs) {
            size_t count = 0;
            if (span) {
                // The table holds a (dz, dy) row of slots contiguously. Every slot's entry is
                // written, and kept when its box meets the run's (no branch to mispredict).
                int64_t slot = 0;
                for (int dz = -dz_max; dz <= dz_max; ++dz)
                    for (int dy = -m_reach.xy; dy <= m_reach.xy; ++dy, slot += row) {
                        const int64_t first =
                            r.base + ((dz + dz_max) * span[1] + (dy + m_reach.xy)) * span[0] * m_p.instances;
                        const Scratch::Box* boxes = &s.boxes[static_cast<size_t>(first)];
                        const float fdy = static_cast<float>(dy), fdz = static_cast<float>(dz);
                        int64_t t = 0;
                        for (int dx = -m_reach.xy; dx <= m_reach.xy; ++dx) {
                            const float fdx = static_cast<float>(dx);
                            for (int inst = 0; inst < m_p.instances; ++inst, ++t) {
                                const Scratch::Box& x = boxes[t];
                                const float bx = x.cx + fdx, by = x.cy + fdy, bz = x.cz + fdz;
                                const int miss =
                                    int{r.x1 < bx - x.ex} | int{r.x0 > bx + x.ex} | int{r.y1 < by - x.ey} |
                                    int{r.y0 > by + x.ey} |
                                    (int{volume} & (int{r.z1 < bz - x.ez} | int{r.z0 > bz + x.ez}));
                                s.hits[count] = {static_cast<uint32_t>(slot + t),
                                                 static_cast<uint32_t>(first + t)};
                                count += static_cast<size_t>(1 - miss);
                            }
                        }
                    }
            } else {
                s.bombs.resize(slots);
                int64_t slot = 0;
                for (int dz = -dz_max; dz <= dz_max; ++dz)
                    for (int dy = -m_reach.xy; dy <= m_reach.xy; ++dy)
                        for (int dx = -m_reach.xy; dx <= m_reach.xy; ++dx)
                            for (int inst = 0; inst < m_p.instances; ++inst, ++slot) {
                                Bomb& bomb = s.bombs[static_cast<size_t>(slot)];
                                bomb = make_bomb(wrapped(r.ci + dx, wrap[0]), wrapped(r.cj + dy, wrap[1]),
                                                 volume ? wrapped(r.ck + dz, wrap[2]) : 0, wrap, inst);
                                // The bomb's shape's box, in the run's cell units, against the
                                // run's box (visit_slot tests the square's: the bombs it adds
                                // cover none of the run's points).
                                const float bx = bomb.cx + static_cast<float>(dx),
                                            by = bomb.cy + static_cast<float>(dy),
                                            bz = bomb.cz + static_cast<float>(dz);
                                if (!bomb.present || r.x1 < bx - bomb.rx || r.x0 > bx + bomb.rx ||
                                    r.y1 < by - bomb.ry || r.y0 > by + bomb.ry ||
                                    (volume && (r.z1 < bz - bomb.ez || r.z0 > bz + bomb.ez)))
                                    continue;
                                s.stack[count++] = {bomb.key, slot, static_cast<size_t>(slot), bx, by, bz};
                            }
            }
            const std::vector<Bomb>& bombs = span ? s.table : s.bombs;
            if (span)
                for (size_t k = 0; k < count; ++k) {
                    const Scratch::Hit h = s.hits[k];
                    const Scratch::Box& x = s.boxes[h.bomb];
                    const float* d = m_slot_offsets[h.slot].data();
                    s.stack[k] = {s.table[h.bomb].key, h.slot, h.bomb, x.cx + d[0], x.cy + d[1], x.cz + d[2]};
                }
            // Stacking order (a handful of bombs: insertion sort).
            for (size_t k = 1; k < count; ++k) {
                const Scratch::StackEntry e = s.stack[k];
                size_t j = k;
                for (; j > 0 && (s.stack[j - 1].key < e.key ||
                                 (s.stack[j - 1].key == e.key && s.stack[j - 1].slot < e.slot));
                     --j)
                    s.stack[j] = s.stack[j - 1];
                s.stack[j] = e;
            }
            s.sorted.resize(count);
            for (size_t k = 0; k < count; ++k) {
                const Scratch::StackEntry& e = s.stack[k];
                noise::BombLayer& layer = s.sorted[k];
                layer = span ? s.templates[e.bomb] : make_layer(bombs[e.bomb]);
                layer.frame.bx = e.bx;
                layer.frame.by = e.by;
                layer.frame.bz = e.bz;
            }
            float* run_planes[3];
            for (int c = 0; c < channels; ++c) run_planes[c] = planes[c] + r.begin;
            noise::bomb_topmost(params, s.sorted.data(), s.sorted.size(), &s.fx[r.begin], &s.fy[r.begin],
                                &s.fz[r.begin], r.end - r.begin, channels, run_planes,
                                front_value ? front_value + r.begin : nullptr,
                                front_id ? front_id + r.begin : nullptr);
        }
    }

    /// One slot (neighbour offset and instance) for every point of the block. `offset` is
    /// the slot's place in the dense table, or -1 to make bombs as they come.
    void visit_slot(EvalContext& ctx, const Block& b, Scratch& s, const int64_t* wrap, int dx, int dy, int dz,
                    int inst, int64_t offset, const Value& out) const {
        const bool volume = m_p.volume;
        s.bombs.clear();
        s.segments.clear();
        size_t m = 0;
        const float fdx = static_cast<float>(dx), fdy = static_cast<float>(dy), fdz = static_cast<float>(dz);
        for (const Run& r : s.runs) {
            const Bomb* bomb;
            if (offset >= 0) {
                bomb = &s.table[static_cast<size_t>(r.base + offset)];
            } else {
                s.bombs.push_back(make_bomb(wrapped(r.ci + dx, wrap[0]), wrapped(r.cj + dy, wrap[1]),
                                            volume ? wrapped(r.ck + dz, wrap[2]) : 0, wrap, inst));
                bomb = &s.bombs.back();
            }
            // The bomb's box, in the run's cell units, against the run's box.
            const float bx = bomb->cx + fdx, by = bomb->cy + fdy, bz = bomb->cz + fdz;
            if (!bomb->present || r.x1 < bx - bomb->ex || r.x0 > bx + bomb->ex || r.y1 < by - bomb->ey ||
                r.y0 > by + bomb->ey || (volume && (r.z1 < bz - bomb->ez || r.z0 > bz + bomb->ez)))
                continue;
            const noise::BombFrame frame{
                bx, by, bz, bomb->m00, bomb->m01, bomb->m10, bomb->m11, bomb->inv_scale, volume};
            const size_t count =
                noise::bomb_cover(frame, &s.fx[r.begin], &s.fy[r.begin], &s.fz[r.begin], r.end - r.begin,
                                  static_cast<int32_t>(r.begin), &s.lx[m], &s.ly[m], &s.lz[m], &s.sel[m]);
            if (count > 0) s.segments.push_back({m, m + count, bomb});
            m += count;
        }
        if (m == 0) return;

        // The stamp, only at the points this slot's bombs cover, in their local coordinates.
        Value stamp;
        if (m_needs_stamp) {
            const size_t padded = noise::pad_to_granule(m);
            Block local =
                ctx.derive(b, !volume, 0.0f, {kStampPeriod, kStampPeriod, kStampPeriod}, m_stamp_stretch);
            local.n = padded;
            float* x = local.storage.mutable_plane(0);
            float* y = local.storage.mutable_plane(1);
            float* z = local.storage.mutable_plane(2);
            for (const Segment& g : s.segments)
                for (size_t k = g.begin; k < g.end; ++k) {
                    x[k] = s.lx[k] + g.bomb->ox;
                    y[k] = s.ly[k] + g.bomb->oy;
                    z[k] = volume ? s.lz[k] + g.bomb->oz : 0.0f;
                }
            for (size_t k = m; k < padded; ++k) {
                x[k] = x[m - 1];
                y[k] = y[m - 1];
                z[k] = z[m - 1];
            }
            stamp = ctx.input(m_p.stamp, local);
        } else if (m_p.stamp.is_constant()) {
            stamp = ctx.input(m_p.stamp, b);  // costs nothing
        }
        // Not evaluated: a constant (read at index 0), or not needed for this output.
        const bool constant_stamp = !m_needs_stamp;
        const bool has_stamp = stamp.valid();

        const int channels = out.channels();
        const bool want_colour = m_p.output == Output::Value;
        noise::bomb_alpha(m_shape, s.lx.data(), s.ly.data(), s.lz.data(), m, s.alpha.data());
        if (m_p.shape == Shape::Input && has_stamp)
            for (size_t k = 0; k < m; ++k) {
                const size_t si = constant_stamp ? 0 : k;
                const float lum = stamp.channels() == 3
                                      ? luminance(stamp.plane(0)[si], stamp.plane(1)[si], stamp.plane(2)[si])
                                      : stamp.plane(0)[si];
                s.alpha[k] *= std::clamp(lum, 0.0f, 1.0f);
            }
        for (const Segment& g : s.segments) {
            const Bomb& bk = *g.bomb;
            for (size_t k = g.begin; k < g.end; ++k) {
                const size_t si = constant_stamp ? 0 : k;
                const float a = s.alpha[k];
                if (!(a > 0.0f)) continue;
                const size_t i = static_cast<size_t>(s.sel[k]);
                if (bk.key > s.best[i]) {
                    s.best[i] = bk.key;
                    s.front_value[i] = bk.value;
                    s.front_id[i] = bk.id;
                }
                float c[3] = {0, 0, 0};
                if (want_colour)
                    for (int ch = 0; ch < channels; ++ch)
                        c[ch] = (has_stamp ? stamp.plane(ch)[si] : 1.0f) * bk.gain[ch];
                switch (m_p.blend) {
                    case Blend::Max:
                        s.mask[i] = std::max(s.mask[i], a);
                        for (int ch = 0; ch < channels && want_colour; ++ch) {
                            float* o = out.mutable_plane(ch);
                            o[i] = std::max(o[i], c[ch] * a);
                        }
                        break;
                    case Blend::Add:
                        s.mask[i] += a;
                        for (int ch = 0; ch < channels && want_colour; ++ch)
                            out.mutable_plane(ch)[i] += c[ch] * a;
                        break;
                    case Blend::Topmost:
                        insert_fragment(s, i, bk.key, a, c);
                        break;
                }
            }
        }
    }

    /// Adds a fragment to point i's list, kept sorted front first, cut after the first opaque
    /// fragment and at kMaxFragments: what is dropped could never show, or is the deepest
    /// layer. The list is the same whatever order the fragments come in.
    static void insert_fragment(Scratch& s, size_t i, uint64_t key, float a, const float* c) {
        uint64_t* keys = &s.frag_key[i * kMaxFragments];
        float* as = &s.frag_a[i * kMaxFragments];
        float* cs = &s.frag_c[3 * i * kMaxFragments];
        int count = s.count[i];
        int pos = 0;
        while (pos < count && keys[pos] > key) ++pos;
        if (pos > 0 && as[pos - 1] >= 1.0f) return;  // behind an opaque fragment
        if (pos >= kMaxFragments) return;
        const int last = std::min(count, kMaxFragments - 1);
        for (int k = last; k > pos; --k) {
            keys[k] = keys[k - 1];
            as[k] = as[k - 1];
            std::memcpy(cs + 3 * k, cs + 3 * (k - 1), 3 * sizeof(float));
        }
        keys[pos] = key;
        as[pos] = a;
        std::memcpy(cs + 3 * pos, c, 3 * sizeof(float));
        count = last + 1;
        if (a >= 1.0f) count = pos + 1;
        s.count[i] = count;
    }

    void finish(Scratch& s, size_t n, const Value& out) const {
        switch (m_p.output) {
            case Output::Random:
                std::copy_n(s.front_value.begin(), n, out.mutable_plane(0));
                break;
            case Output::Id:
                std::copy_n(s.front_id.begin(), n, out.mutable_plane(0));
                break;
            case Output::Mask:
                if (m_p.blend == Blend::Topmost)
                    composite(s, n, nullptr, 0, out.mutable_plane(0));
                else
                    std::copy_n(s.mask.begin(), n, out.mutable_plane(0));
                break;
            case Output::Value:
                if (m_p.blend == Blend::Topmost)
                    for (int ch = 0; ch < out.channels(); ++ch)
                        composite(s, n, &s.frag_c, ch, out.mutable_plane(ch));
                break;
        }
    }

    /// Over-compositing of each point's fragments, back to front, over a zero background:
    /// channel `ch` of the colours, or the coverage when `colours` is null.
    static void composite(const Scratch& s, size_t n, const std::vector<float>* colours, int ch, float* dst) {
        for (size_t i = 0; i < n; ++i) {
            float acc = 0.0f;
            for (int k = s.count[i] - 1; k >= 0; --k) {
                const size_t f = i * kMaxFragments + static_cast<size_t>(k);
                const float a = s.frag_a[f];
                const float v = colours ? (*colours)[3 * f + static_cast<size_t>(ch)] : 1.0f;
                acc = acc * (1.0f - a) + v * a;
            }
            dst[i] = acc;
        }
    }

    BombParams m_p;
    Reach m_reach;
    uint64_t m_uid = 0;  // tells this node's table from other nodes' in the shared scratch
    bool m_needs_stamp = false;
    bool m_stack = false;                              // topmost without a stamp to evaluate: eval_stack
    std::vector<std::array<float, 3>> m_slot_offsets;  // per slot: its neighbour cell's offset
    float m_stamp_stretch = 1.0f;
    noise::BombShapeParams m_shape;
};

ValueType bomb_output_type(const NodeArgs& a) {
    if (a.choice("output") != "value") return ValueType::Float;
    const bool colour = a.input("stamp").type == ValueType::Color || a.number("color_variation") > 0.0;
    return colour ? ValueType::Color : ValueType::Float;
}

void check_bomb(const NodeArgs& a, NodeReporter& r) {
    if (a.number("scale_min") > a.number("scale_max"))
        r.error("scale_max", "must be at least scale_min (" + format_field_number(a.number("scale_min")) +
                                 "), got " + format_field_number(a.number("scale_max")));
    if (a.number("rotation_min") > a.number("rotation_max"))
        r.error("rotation_max", "must be at least rotation_min (" +
                                    format_field_number(a.number("rotation_min")) + "), got " +
                                    format_field_number(a.number("rotation_max")));
    if (a.tileable && tiling_count(a.number("cells")) != a.number("cells"))
        r.warning("cells", "is rounded to " + format_field_number(tiling_count(a.number("cells"))) +
                               " so that the texture tiles (set \"tileable\": false to keep it)");
}

}  // namespace

void register_bombing_nodes(NodeRegistry& registry) {
    NodeType t;
    t.name = "bomb";
    t.group = "bombing";
    t.description =
        "Texture bombing (Glanville, GPU Gems ch. 20; Substance's Tile Sampler): a grid of `cells` "
        "per unit, each dropping up to `instances` bombs with probability `density`, at a random "
        "position (`jitter`), rotation, scale, value and tint. A bomb covers a square `scale` cells "
        "wide; its look is its shape times the `stamp` input, which is evaluated in the bomb's "
        "local coordinates: (0.5, 0.5) at its centre, the unit square its extent (z = 0 in the "
        "plane, local z in a volume). Overlaps follow `priority` and `blend`. `output` picks the "
        "colour or value (0 where there is no bomb), the coverage mask (in [0, 1]; up to "
        "`instances` times more with `add`), the front bomb's random value in [0, 1) or its id (a "
        "whole number from 1, 0 where there is no bomb; exact below 2^24). In a tileable graph the "
        "cell grid wraps with the tile, so bombs across an edge reappear on the other side.";
    t.fields = {
        number_field("cells", 8, 1, 256,
                     "Grid cells per unit along each axis; rounded to an integer in tileable graphs."),
        integer_field("instances", 1, 1, 16, "Bomb slots per cell."),
        number_field("density", 1, 0, 1, "Probability that a slot drops its bomb."),
        number_field("jitter", 1, 0, 1,
                     "Random offset of a bomb from its cell centre, as a fraction of the cell (0: centred)."),
        number_field("rotation_min", 0, -3600, 3600, "Smallest rotation about z, in degrees."),
        number_field("rotation_max", 360, -3600, 3600,
                     "Largest rotation about z, in degrees (>= rotation_min)."),
        number_field("scale_min", 0.5, 0.01, 4,
                     "Smallest bomb size: the width of its square (a disc's diameter) in cells."),
        number_field("scale_max", 1, 0.01, 4, "Largest bomb size, in cells (>= scale_min)."),
        number_field("value_variation", 0, 0, 1,
                     "Random darkening per bomb: the value is multiplied by 1 - value_variation * (1 - "
                     "random)."),
        number_field("color_variation", 0, 0, 1,
                     "Random tint per bomb: each channel is multiplied by 1 - color_variation * (1 - u), u "
                     "uniform per channel. Above 0 the value output is a colour."),
        enum_field("shape", "disc", {"disc", "square", "ellipse", "input"},
                   "The bomb's shape within its square: a disc (sphere), the square (cube), an ellipse "
                   "(ellipsoid) of `aspect`, or `input`: the square with the stamp (clamped to [0, 1], "
                   "luminance for colours) as its coverage."),
        number_field(
            "softness", 0.1, 0, 1,
            "Width of the soft edge, as a fraction of the shape's radius, inside the shape (0: hard)."),
        number_field("aspect", 0.5, 0.05, 1, "Height over width of the ellipse (y over x, before rotation)."),
        input_field("stamp", InputType::Any, 1.0,
                    "The bomb's look, evaluated in its local coordinates (a noise, a pattern, an image, a "
                    "sub-graph); multiplies the shape. Its domain period is 16 (it need not tile)."),
        bool_field("stamp_offset", false,
                   "Shift each bomb's local coordinates by random whole numbers in [0, 16), so a noise "
                   "stamp differs from bomb to bomb."),
        enum_field("priority", "random", {"random", "value"},
                   "Which bomb lies on top: a random order, or the bomb with the higher random value "
                   "(the brighter one with value_variation). Ties go to the larger id."),
        enum_field("blend", "topmost", {"topmost", "max", "add"},
                   "How overlapping bombs combine: painted over each other in priority order, the "
                   "maximum, or the sum."),
        enum_field("output", "value", {"value", "mask", "random", "id"},
                   "What the node gives: the bombs' colour or value, their coverage, or the front "
                   "bomb's random value or id."),
        enum_field("domain", "plane", {"plane", "volume"},
                   "plane: bombs on a 2D grid in (x, y), the same at every z (2D bakes); volume: bombs in "
                   "a 3D grid of cells (spheres, cubes, ellipsoids), for 3D bakes."),
        integer_field("seed", 0, 0, static_cast<int>(kMaxSeed),
                      "Random seed of the bombs' placement and variation."),
    };
    t.output_type = bomb_output_type;
    t.check = check_bomb;
    t.input_periods = [](const NodeArgs&, const Period&) {
        return std::vector<Period>{{kStampPeriod, kStampPeriod, kStampPeriod}};
    };
    t.bandwidth = [](const NodeArgs& a, double inputs) {
        // The stamp is read cells / scale_min local units per unit; the shapes themselves hold
        // about one cycle per local unit (more at hard edges).
        const double cells = a.tileable ? tiling_count(a.number("cells")) : a.number("cells");
        return std::max(inputs, 1.0) * cells / a.number("scale_min");
    };
    t.create = [](const NodeArgs& a) { return std::make_unique<BombNode>(bomb_params(a)); };
    registry.add(std::move(t));
}

}  // namespace texgraph
