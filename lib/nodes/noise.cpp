// Noise family: lattice noises evaluated at the block's coordinates.

#include <algorithm>
#include <cmath>

#include "noise/perlin.hpp"
#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

/// The frequency a tileable graph uses: the nearest integer, at least 1 (0 stays 0), so
/// that the unit square holds a whole number of lattice cells.
double tiling_frequency(double f) {
    if (f == 0.0) return 0.0;
    return std::copysign(std::max(1.0, std::round(std::fabs(f))), f);
}

noise::PerlinParams perlin_params(const NodeArgs& a) {
    noise::PerlinParams p;
    const auto f = a.vector("frequency"), o = a.vector("offset");
    for (int k = 0; k < 3; ++k) {
        const double fk = a.tileable ? tiling_frequency(f[k]) : f[k];
        // Tiling: the lattice period is the frequency; otherwise Perlin's own 256.
        p.period[k] = a.tileable ? std::max(1, static_cast<int>(std::fabs(fk))) : noise::kMaxPeriod;
        p.frequency[k] = static_cast<float>(fk);
        p.offset[k] = static_cast<float>(o[k]);
    }
    return p;
}

class PerlinNode final : public NodeImpl {
public:
    explicit PerlinNode(const NodeArgs& a)
        : m_lattice(static_cast<uint32_t>(a.integer("seed")), perlin_params(a)) {}

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        if (b.z_const)
            noise::perlin_block_planar(m_lattice, b.x, b.y, b.z_value, b.n, out.mutable_plane(0));
        else
            noise::perlin_block(m_lattice, b.x, b.y, b.z, b.n, out.mutable_plane(0));
    }

private:
    noise::PerlinLattice m_lattice;
};

void check_tiling_frequency(const NodeArgs& a, NodeReporter& r) {
    if (!a.tileable) return;
    const auto f = a.vector("frequency");
    for (int k = 0; k < 3; ++k) {
        const double t = tiling_frequency(f[k]);
        if (std::fabs(t) > noise::kMaxPeriod) {
            r.error("frequency", "must be in [-256, 256] in a tileable graph (the lattice repeats every "
                                 "256 cells), got " + format_field_number(f[k]));
            return;
        }
        if (t != f[k]) {
            r.warning("frequency", "is rounded to " + format_field_number(t) +
                                       " so that the texture tiles (set \"tileable\": false to keep it)");
            return;
        }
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
    perlin.create = [](const NodeArgs& a) { return std::make_unique<PerlinNode>(a); };
    registry.add(std::move(perlin));
}

}  // namespace texgraph
