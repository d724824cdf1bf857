// Noise family: lattice noises evaluated at the block's coordinates.
//
// perlin keeps Perlin's permutation tables (one per lattice period); simplex, value,
// cellular and white_noise hash their lattice cells (noise/lattice_hash.hpp) and need no
// tables, so any integer period works and their parameters are derived per block.

#include <algorithm>
#include <cmath>

#include "nodes/lattice.hpp"
#include "nodes/nodes.hpp"
#include "noise/cellular.hpp"
#include "noise/perlin.hpp"
#include "noise/simplex.hpp"
#include "noise/value.hpp"

namespace texgraph {

namespace {

noise::PerlinParams perlin_params(const NodeArgs& a, const Period& domain) {
    noise::PerlinParams p;
    const auto f = a.vector("frequency"), o = a.vector("offset");
    const auto shift = lattice_shift(static_cast<uint32_t>(a.integer("seed")), domain);
    for (int k = 0; k < 3; ++k) {
        const double fk = a.tileable ? tiling_frequency(f[k]) : f[k];
        // Tiling: the lattice repeats with the domain period; otherwise Perlin's own 256.
        p.period[k] = a.tileable ? lattice_period(fk * domain[k]) : noise::kMaxPeriod;
        p.frequency[k] = static_cast<float>(fk);
        p.offset[k] = static_cast<float>(o[k]) + shift[k];
    }
    return p;
}

/// The lattices a perlin node needs: one per distinct lattice (period and shift; domain
/// periods the analysis announced twice share one), and for each domain period the index of
/// its lattice.
struct LatticePlan {
    std::vector<noise::PerlinParams> lattices;
    std::vector<std::pair<Period, size_t>> by_period;
};

LatticePlan plan_lattices(const NodeArgs& a) {
    LatticePlan plan;
    std::vector<Period> periods = a.periods;
    if (periods.empty()) periods.push_back({1.0, 1.0, 1.0});
    for (const Period& d : periods) {
        const noise::PerlinParams prm = perlin_params(a, d);
        size_t index = plan.lattices.size();
        for (size_t i = 0; i < plan.lattices.size(); ++i)
            if (same_lattice(plan.lattices[i], prm)) index = i;
        if (index == plan.lattices.size()) plan.lattices.push_back(prm);
        plan.by_period.push_back({d, index});
    }
    return plan;
}

class PerlinNode final : public NodeImpl {
public:
    explicit PerlinNode(const NodeArgs& a) {
        const auto seed = static_cast<uint32_t>(a.integer("seed"));
        LatticePlan plan = plan_lattices(a);
        for (const auto& prm : plan.lattices) m_lattices.add(seed, prm);
        m_by_period = std::move(plan.by_period);
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        const noise::PerlinLattice& lat = lattice_for(b.period);
        if (b.z_const)
            noise::perlin_block_planar(lat, b.x, b.y, b.z_value, b.n, out.mutable_plane(0));
        else
            noise::perlin_block(lat, b.x, b.y, b.z, b.n, out.mutable_plane(0));
    }

    void eval_scaled(EvalContext&, const Block& b, float scale, const Period& period,
                     const Value& out) const override {
        const noise::PerlinLattice& lat = lattice_for(period);
        if (b.z_const)
            noise::perlin_block_planar(lat, b.x, b.y, b.z_value, b.n, out.mutable_plane(0), scale);
        else
            noise::perlin_block(lat, b.x, b.y, b.z, b.n, out.mutable_plane(0), scale);
    }

private:
    const noise::PerlinLattice& lattice_for(const Period& p) const {
        // Tileable or not, each domain period (each fractal octave) has its own shift.
        for (const auto& [period, index] : m_by_period)
            if (same_period(period, p)) return m_lattices[index];
        // A period the analysis did not announce (not reached by the compiler's graphs): the
        // unit-domain lattice.
        return m_lattices[m_by_period.front().second];
    }

    PerlinLatticeSet m_lattices;
    std::vector<std::pair<Period, size_t>> m_by_period;
};

/// Whether a node is in its 2D form (`dimensions` = "2d": simplex, cellular).
bool two_dimensional(const NodeArgs& a) { return a.has("dimensions") && a.choice("dimensions") == "2d"; }

// --- Hash-based noises: simplex, value, cellular, white_noise ------------------------------

/// The lattice period of a hash-based noise for `cells` lattice cells across the domain
/// period: the rounded cell count, or, beyond `max` (deep fractal octaves), a divisor of it
/// below that found by removing its small prime factors. Any divisor keeps the noise
/// periodic with the domain; `even` keeps a factor 2 (the rows of 2D simplex noise).
int hash_lattice_period(double cells, bool even = false, long long max = noise::kMaxHashPeriod) {
    if (!(std::fabs(cells) < 1e15)) return static_cast<int>(max);
    long long c = std::max(1LL, std::llround(std::fabs(cells)));
    if (even && c % 2 == 0) return 2 * hash_lattice_period(static_cast<double>(c / 2), false, max / 2);
    while (c > max) {
        long long d = 2;
        while (d < 1000 && c % d != 0) ++d;
        if (d == 1000) return static_cast<int>(max);  // no small factor: tiling is lost this deep
        c /= d;
    }
    return static_cast<int>(c);
}

/// How a hash-based node reads its fields into lattice parameters.
struct LatticeRule {
    bool has_offset = true;
    bool even_rows = false;  // 2D simplex noise: y periods even
    bool two_d = false;      // x and y only
    bool shifted = false;    // each octave's lattice shifted (lattice_shift)
};

/// A hash-based node's lattice fields, read once.
struct LatticeFields {
    std::array<double, 3> frequency{};  // as used (rounded in tileable graphs)
    std::array<float, 3> offset{};
    uint32_t seed = 0;
    bool tileable = true;
    bool even_rows = false;
    bool shifted = false;
};

LatticeFields read_lattice(const NodeArgs& a, const LatticeRule& rule) {
    LatticeFields l;
    const auto f = a.vector("frequency");
    const std::array<double, 3> o = rule.has_offset ? a.vector("offset") : std::array<double, 3>{};
    for (int k = 0; k < 3; ++k) {
        l.frequency[k] = used_frequency(a, f[k], k, rule.even_rows);
        l.offset[k] = static_cast<float>(o[k]);
    }
    l.seed = static_cast<uint32_t>(a.integer("seed"));
    l.tileable = a.tileable;
    l.even_rows = rule.even_rows;
    l.shifted = rule.shifted;
    return l;
}

/// The lattice parameters at the domain period `domain`: the periods are the cells across it.
noise::LatticeParams lattice_at(const LatticeFields& l, const Period& domain) {
    noise::LatticeParams p;
    const auto shift = l.shifted ? lattice_shift(l.seed, domain) : std::array<float, 3>{};
    for (int k = 0; k < 3; ++k) {
        p.frequency[k] = static_cast<float>(l.frequency[k]);
        p.offset[k] = l.offset[k] + shift[k];
        p.period[k] = l.tileable ? hash_lattice_period(l.frequency[k] * domain[k], k == 1 && l.even_rows) : 0;
    }
    p.seed = l.seed;
    return p;
}

/// The highest |frequency| the node uses, in lattice cells per unit.
double max_frequency(const NodeArgs& a, const LatticeRule& rule) {
    double f = 0.0;
    const auto v = a.vector("frequency");
    for (int k = 0; k < (rule.two_d ? 2 : 3); ++k)
        f = std::max(f, std::fabs(used_frequency(a, v[k], k, rule.even_rows)));
    return f;
}

/// The rules of each hash-based node.
LatticeRule simplex_rule(const NodeArgs& a) { return {true, two_dimensional(a), two_dimensional(a), true}; }
LatticeRule cellular_rule(const NodeArgs& a) { return {true, false, two_dimensional(a)}; }
LatticeRule value_rule(const NodeArgs&) { return {true, false, false, true}; }
LatticeRule white_rule(const NodeArgs&) { return {false, false, false}; }

template <LatticeRule (*kRule)(const NodeArgs&)>
void check_hash_frequency(const NodeArgs& a, NodeReporter& r) {
    if (a.tileable) warn_if_frequency_rounded(a, r, kRule(a).even_rows);
}

/// A hash-based noise node: Kernel::run(params, block, scale, out) evaluates the kernel with
/// the lattice parameters of the block's domain period (computed per block: there are no
/// tables to build, and an unannounced period still tiles).
template <class Kernel>
class HashNoiseNode final : public NodeImpl {
public:
    HashNoiseNode(const NodeArgs& a, Kernel kernel, const LatticeRule& rule)
        : m_lattice(read_lattice(a, rule)), m_kernel(std::move(kernel)) {}

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        m_kernel.run(lattice_at(m_lattice, b.period), b, 1.0f, out.mutable_plane(0));
    }

    void eval_scaled(EvalContext&, const Block& b, float scale, const Period& period,
                     const Value& out) const override {
        m_kernel.run(lattice_at(m_lattice, period), b, scale, out.mutable_plane(0));
    }

private:
    LatticeFields m_lattice;
    Kernel m_kernel;
};

struct SimplexKernel {
    bool two_d = false;
    void run(const noise::LatticeParams& p, const Block& b, float scale, float* out) const {
        if (two_d)
            noise::simplex2_block(p, b.x, b.y, b.n, out, scale);
        else if (b.z_const)
            noise::simplex_block_planar(p, b.x, b.y, b.z_value, b.n, out, scale);
        else
            noise::simplex_block(p, b.x, b.y, b.z, b.n, out, scale);
    }
};

struct ValueKernel {
    void run(const noise::LatticeParams& p, const Block& b, float scale, float* out) const {
        if (b.z_const)
            noise::value_block_planar(p, b.x, b.y, b.z_value, b.n, out, scale);
        else
            noise::value_block(p, b.x, b.y, b.z, b.n, out, scale);
    }
};

struct CellularKernel {
    noise::CellularParams cell;
    bool two_d = false;
    void run(const noise::LatticeParams& p, const Block& b, float scale, float* out) const {
        noise::CellularParams c = cell;
        c.lattice = p;
        if (two_d)
            noise::cellular2_block(c, b.x, b.y, b.n, out, scale);
        else if (b.z_const)
            noise::cellular_block_planar(c, b.x, b.y, b.z_value, b.n, out, scale);
        else
            noise::cellular_block(c, b.x, b.y, b.z, b.n, out, scale);
    }
};

struct WhiteKernel {
    void run(const noise::LatticeParams& p, const Block& b, float scale, float* out) const {
        noise::white_block(p, b.x, b.y, b.z, b.n, out, scale);
    }
};

template <class Kernel>
std::unique_ptr<NodeImpl> make_hash_node(const NodeArgs& a, Kernel k, const LatticeRule& rule) {
    return std::make_unique<HashNoiseNode<Kernel>>(a, std::move(k), rule);
}

noise::CellularMetric cellular_metric(const std::string& s) {
    if (s == "manhattan") return noise::CellularMetric::Manhattan;
    if (s == "chebyshev") return noise::CellularMetric::Chebyshev;
    return noise::CellularMetric::Euclidean;
}

noise::CellularOutput cellular_output(const std::string& s) {
    if (s == "f2") return noise::CellularOutput::F2;
    if (s == "f2_minus_f1") return noise::CellularOutput::F2MinusF1;
    if (s == "cell_value") return noise::CellularOutput::CellValue;
    return noise::CellularOutput::F1;
}

FieldSpec frequency_field(double default_value, double max, const char* doc) {
    return vector_field("frequency", {default_value, default_value, default_value}, -max, max, doc);
}

FieldSpec offset_field() {
    return vector_field("offset", {0, 0, 0}, -1e6, 1e6,
                        "Added to the lattice coordinates (in cells), a number or [x, y, z].");
}

}  // namespace

void register_noise_nodes(NodeRegistry& registry) {
    NodeType perlin;
    perlin.name = "perlin";
    perlin.group = "noise";
    perlin.description =
        "Ken Perlin's improved noise (2002) at frequency * p + offset + shift, in [-1, 1]. In a "
        "tileable graph the lattice period is the frequency, rounded to an integer, so the unit "
        "square holds whole cells and the texture tiles. The seed picks the permutation and a "
        "shift of the lattice by a fraction of a cell in x and y, its own for each fractal "
        "octave, so that no lattice line falls on the tile border and the octaves' lines never "
        "coincide. A 2D bake is the z = 0 slice of the volume.";
    perlin.fields = {
        vector_field("frequency", {4, 4, 4}, -4096, 4096,
                     "Lattice cells per unit, a number or per axis [x, y, z]."),
        vector_field("offset", {0, 0, 0}, -1e6, 1e6,
                     "Added to the lattice coordinates (in cells, beside the seed's shift), a number or "
                     "[x, y, z]."),
        seed_field(),
    };
    perlin.fixed_output = InputType::Float;
    perlin.check = [](const NodeArgs& a, NodeReporter& r) { check_tiling_frequency(a, r); };
    perlin.memory_bytes = [](const NodeArgs& a) {
        std::vector<std::pair<uint32_t, noise::PerlinParams>> lattices;
        for (const auto& prm : plan_lattices(a).lattices) lattices.push_back({0, prm});
        return PerlinLatticeSet::table_bytes(lattices);
    };
    perlin.bandwidth = [](const NodeArgs& a, double) {
        // Gradient noise has its energy below one cycle per lattice cell.
        double f = 0.0;
        for (double v : a.vector("frequency"))
            f = std::max(f, std::fabs(a.tileable ? tiling_frequency(v) : v));
        return f;
    };
    perlin.create = [](const NodeArgs& a) { return std::make_unique<PerlinNode>(a); };
    registry.add(std::move(perlin));

    NodeType simplex;
    simplex.name = "simplex";
    simplex.group = "noise";
    simplex.description =
        "Simplex noise at frequency * p + offset, in [-1, 1] (mean 0; standard deviation about 0.39 "
        "in 3D, 0.48 in 2D), on the lattices of Gustavson and McEwan's tiling simplex noise "
        "(psrdnoise): in 3D the body-centred cubic lattice, whose tetrahedra give less grid-aligned "
        "features than perlin, a 2D bake being its z = 0 slice; in 2D (dimensions \"2d\") a lattice "
        "of triangles in the plane, z ignored, a volume bake extruding it. Both lattices are "
        "axis-aligned, so in a tileable graph they repeat with the frequency rounded to an integer "
        "on each axis (in 2D, y to an even number: its rows repeat in pairs). As perlin's, the "
        "lattice is shifted in x and y by a seeded fraction of a cell, its own for each fractal "
        "octave.";
    simplex.fields = {
        frequency_field(4, 4096,
                        "Lattice cells per unit, a number or per axis [x, y, z]. A 3D cell holds two "
                        "lattice points, a 2D cell one."),
        vector_field("offset", {0, 0, 0.25}, -1e6, 1e6,
                     "Added to the lattice coordinates (in cells), a number or [x, y, z]. The default "
                     "quarter cell in z keeps 2D bakes between the lattice's planes, where its slice "
                     "shows no grid of lattice points."),
        enum_field("dimensions", "3d", {"3d", "2d"},
                   "3d: noise of (x, y, z); 2d: noise of (x, y) on a triangle lattice, cheaper and "
                   "more even in a 2D bake, constant along z."),
        seed_field(),
    };
    simplex.check = check_hash_frequency<simplex_rule>;
    simplex.bandwidth = [](const NodeArgs& a, double) {
        // Gradient noise has its energy below one cycle per lattice spacing; the nearest
        // points are sqrt(3)/2 cells apart in 3D, one cell in 2D.
        return max_frequency(a, simplex_rule(a)) * (two_dimensional(a) ? 1.0 : 2.0 / std::sqrt(3.0));
    };
    simplex.create = [](const NodeArgs& a) {
        return make_hash_node(a, SimplexKernel{two_dimensional(a)}, simplex_rule(a));
    };
    registry.add(std::move(simplex));

    NodeType value;
    value.name = "value";
    value.group = "noise";
    value.description =
        "Value (lattice) noise at frequency * p + offset, in [-1, 1] (mean 0): seeded random values "
        "at the integer lattice points, uniform in [-1, 1), blended with Perlin's quintic fade. "
        "Cheaper and blockier than gradient noise. In a tileable graph the lattice repeats with the "
        "frequency rounded to an integer. As perlin's, the lattice is shifted in x and y by a "
        "seeded fraction of a cell, its own for each fractal octave. A 2D bake is the z = 0 slice "
        "of the volume.";
    value.fields = {
        frequency_field(4, 4096, "Lattice cells per unit, a number or per axis [x, y, z]."),
        offset_field(),
        seed_field(),
    };
    value.check = check_hash_frequency<value_rule>;
    value.bandwidth = [](const NodeArgs& a, double) { return max_frequency(a, value_rule(a)); };
    value.create = [](const NodeArgs& a) { return make_hash_node(a, ValueKernel{}, value_rule(a)); };
    registry.add(std::move(value));

    NodeType cellular;
    cellular.name = "cellular";
    cellular.group = "noise";
    cellular.description =
        "Worley (cellular) noise at frequency * p + offset: one feature point per lattice cell, "
        "jittered inside its cell, and the distance (in cells) from p to the nearest (f1) and second "
        "nearest (f2) points. f1 is at most sqrt(3) (euclidean), 3 (manhattan) or 1 (chebyshev); f2 "
        "and f2 - f1 are non-negative; cell_value is the nearest cell's random value in [0, 1). In a "
        "tileable graph the cells repeat with the frequency rounded to an integer. A 2D bake is the "
        "z = 0 slice of the volume, or with dimensions \"2d\" the plane's own cells (z ignored; f1 at "
        "most sqrt(2), 2 or 1).";
    cellular.fields = {
        frequency_field(4, 4096, "Cells per unit, a number or per axis [x, y, z]."),
        offset_field(),
        number_field("jitter", 1.0, 0.0, 1.0,
                     "How far a feature point may stray from its cell's centre: 0 is the regular "
                     "grid of centres, 1 anywhere in the cell."),
        enum_field("metric", "euclidean", {"euclidean", "manhattan", "chebyshev"},
                   "Distance: euclidean (round cells), manhattan (diamonds) or chebyshev (squares)."),
        enum_field("output", "f1", {"f1", "f2", "f2_minus_f1", "cell_value"},
                   "What to output: f1, f2, f2_minus_f1 (0 on the cell borders) or cell_value (flat "
                   "cells, a random value in [0, 1) each)."),
        enum_field("dimensions", "3d", {"3d", "2d"},
                   "3d: cells of the volume (a 2D bake cuts them at z = 0, so they look of varied "
                   "sizes); 2d: cells of the plane (x, y), three times cheaper, constant along z."),
        seed_field(),
    };
    cellular.check = check_hash_frequency<cellular_rule>;
    cellular.bandwidth = [](const NodeArgs& a, double) {
        // The cells' own scale; the creases of f1 and the steps of cell_value are sharper
        // than any band limit.
        return max_frequency(a, cellular_rule(a));
    };
    cellular.create = [](const NodeArgs& a) {
        CellularKernel k;
        k.cell.jitter = static_cast<float>(a.number("jitter"));
        k.cell.metric = cellular_metric(a.choice("metric"));
        k.cell.output = cellular_output(a.choice("output"));
        k.two_d = two_dimensional(a);
        return make_hash_node(a, k, cellular_rule(a));
    };
    registry.add(std::move(cellular));

    NodeType white;
    white.name = "white_noise";
    white.group = "noise";
    white.description =
        "White noise: a seeded random value, uniform in [0, 1), for each cell floor(frequency * p) "
        "(mean 0.5, variance 1/12), constant within a cell and independent between cells. Set "
        "frequency to the bake size for one value per texel (texel centres fall in distinct cells). "
        "In a tileable graph the cells repeat with the frequency rounded to an integer.";
    white.fields = {
        vector_field("frequency", {256, 256, 256}, 0, 1048576,
                     "Cells per unit, a number or per axis [x, y, z]: the bake size gives one value "
                     "per texel."),
        seed_field(),
    };
    white.check = check_hash_frequency<white_rule>;
    white.bandwidth = [](const NodeArgs& a, double) { return max_frequency(a, white_rule(a)); };
    white.create = [](const NodeArgs& a) { return make_hash_node(a, WhiteKernel{}, white_rule(a)); };
    registry.add(std::move(white));
}

}  // namespace texgraph
