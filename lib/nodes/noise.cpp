// Noise family: lattice noises evaluated at the block's coordinates.

#include <algorithm>
#include <cmath>

#include "nodes/nodes.hpp"
#include "noise/perlin.hpp"

namespace texgraph {

namespace {

/// The frequency a tileable graph uses: the nearest integer, at least 1 (0 stays 0), so
/// that the unit square holds a whole number of lattice cells.
double tiling_frequency(double f) {
    if (f == 0.0) return 0.0;
    return std::copysign(std::max(1.0, std::round(std::fabs(f))), f);
}

/// The lattice period for `cells` lattice cells across the domain period: the largest
/// divisor of the (rounded) cell count that the 256-entry tables can hold. Any divisor
/// keeps the noise periodic with the domain; the largest keeps repetition out of sight
/// (an octave with 384 cells across the tile repeats every 192 cells).
int lattice_period(double cells) {
    // Beyond 2^40 cells across the tile float coordinates cannot resolve a cell anyway.
    if (!(std::fabs(cells) < 1099511627776.0)) return noise::kMaxPeriod;
    const long c = std::max(1L, std::lround(std::fabs(cells)));
    if (c <= noise::kMaxPeriod) return static_cast<int>(c);
    for (long d = noise::kMaxPeriod; d > 1; --d)
        if (c % d == 0) return static_cast<int>(d);
    return 1;
}

noise::PerlinParams perlin_params(const NodeArgs& a, const Period& domain) {
    noise::PerlinParams p;
    const auto f = a.vector("frequency"), o = a.vector("offset");
    for (int k = 0; k < 3; ++k) {
        const double fk = a.tileable ? tiling_frequency(f[k]) : f[k];
        // Tiling: the lattice repeats with the domain period; otherwise Perlin's own 256.
        p.period[k] = a.tileable ? lattice_period(fk * domain[k]) : noise::kMaxPeriod;
        p.frequency[k] = static_cast<float>(fk);
        p.offset[k] = static_cast<float>(o[k]);
    }
    return p;
}

/// The lattices a perlin node needs: one per distinct lattice period (many domain periods
/// share one: every octave past 256 cells, for example), and for each domain period the
/// index of its lattice.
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
            if (plan.lattices[i].period == prm.period) index = i;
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
        for (const auto& prm : plan.lattices)
            m_lattices.push_back(std::make_unique<noise::PerlinLattice>(seed, prm));
        m_by_period = std::move(plan.by_period);
        m_tileable = a.tileable;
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
        if (m_tileable)
            for (const auto& [period, index] : m_by_period)
                if (same_period(period, p)) return *m_lattices[index];
        // Not tileable, or a period the analysis did not announce (not reached by the
        // compiler's graphs): the unit-domain lattice.
        return *m_lattices[m_by_period.front().second];
    }

    std::vector<std::unique_ptr<noise::PerlinLattice>> m_lattices;
    std::vector<std::pair<Period, size_t>> m_by_period;
    bool m_tileable = true;
};

void check_tiling_frequency(const NodeArgs& a, NodeReporter& r) {
    if (!a.tileable) return;
    const auto f = a.vector("frequency");
    bool rounded = false;
    for (int k = 0; k < 3; ++k) {
        const double t = tiling_frequency(f[k]);
        if (std::fabs(t) > noise::kMaxPeriod) {
            r.error("frequency",
                    "must be in [-256, 256] in a tileable graph (the lattice repeats every "
                    "256 cells), got " +
                        format_field_number(f[k]));
            return;
        }
        rounded = rounded || t != f[k];
    }
    if (rounded) {
        std::string to;
        for (int k = 0; k < 3; ++k) to += (k ? ", " : "") + format_field_number(tiling_frequency(f[k]));
        const bool same = f[0] == f[1] && f[1] == f[2];
        r.warning("frequency", "is rounded to " +
                                   (same ? format_field_number(tiling_frequency(f[0])) : "[" + to + "]") +
                                   " so that the texture tiles (set \"tileable\": false to keep it)");
    }
}

}  // namespace

void register_noise_nodes(NodeRegistry& registry) {
    NodeType perlin;
    perlin.name = "perlin";
    perlin.group = "noise";
    perlin.description =
        "Ken Perlin's improved noise (2002) at frequency * p + offset, in [-1, 1]. In a tileable "
        "graph the lattice period is the frequency, rounded to an integer, so the unit square "
        "holds whole cells and the texture tiles. A 2D bake is the z = 0 slice of the volume.";
    perlin.fields = {
        vector_field("frequency", {4, 4, 4}, -4096, 4096,
                     "Lattice cells per unit, a number or per axis [x, y, z]."),
        vector_field("offset", {0, 0, 0}, -1e6, 1e6,
                     "Added to the lattice coordinates (in cells), a number or [x, y, z]."),
        seed_field(),
    };
    perlin.fixed_output = InputType::Float;
    perlin.check = check_tiling_frequency;
    perlin.memory_bytes = [](const NodeArgs& a) {
        size_t bytes = 0;
        for (const auto& prm : plan_lattices(a).lattices)
            bytes += noise::PerlinLattice::table_bytes(prm.period);
        return bytes;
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
}

}  // namespace texgraph
