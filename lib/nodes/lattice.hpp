#pragma once
// Tiling arithmetic shared by the nodes that build periodic lattices (noises, warps).

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "graph/eval.hpp"
#include "graph/node_type.hpp"
#include "noise/hash.hpp"
#include "noise/perlin.hpp"

namespace texgraph {

/// The frequency a tileable graph uses: the nearest integer, at least 1 (0 stays 0), so
/// that the unit square holds a whole number of lattice cells.
inline double tiling_frequency(double f) {
    if (f == 0.0) return 0.0;
    return std::copysign(std::max(1.0, std::round(std::fabs(f))), f);
}

/// A count of cells, squares or copies in a tileable graph: the nearest integer, at least 1.
inline double tiling_count(double v) { return std::max(1.0, std::round(v)); }

/// The lattice period for `cells` lattice cells across the domain period: the largest
/// divisor of the (rounded) cell count that the 256-entry tables can hold. Any divisor
/// keeps the noise periodic with the domain; the largest keeps repetition out of sight
/// (an octave with 384 cells across the tile repeats every 192 cells).
inline int lattice_period(double cells) {
    // Beyond 2^40 cells across the tile float coordinates cannot resolve a cell anyway.
    if (!(std::fabs(cells) < 1099511627776.0)) return noise::kMaxPeriod;
    const long c = std::max(1L, std::lround(std::fabs(cells)));
    if (c <= noise::kMaxPeriod) return static_cast<int>(c);
    for (long d = noise::kMaxPeriod; d > 1; --d)
        if (c % d == 0) return static_cast<int>(d);
    return 1;
}

/// The seeded shift, in lattice cells, of a lattice noise's lattice at domain period
/// `domain`. Octaves of a fractal node see domain periods of lacunarity^i; with lacunarity 2
/// and no shift every octave has a lattice line at p = 0 (the tile border) and on the first
/// octave's lines, where all of them vanish together (Perlin) or peak together (value noise):
/// a straight line an artist sees. So every domain period gets its own fraction of a cell in
/// [0, 1) along x and y, hashed from the seed, the axis and the period: the first octave too
/// (a node on its own), so that the tile border is no lattice line of any octave and its
/// rows and columns are like any other. A constant shift keeps a periodic lattice periodic,
/// and the result is the same in every block and bake. z is not shifted, so 2D bakes stay on
/// the integer lattice plane that the planar fast paths evaluate.
inline std::array<float, 3> lattice_shift(uint32_t seed, const Period& domain) {
    std::array<float, 3> shift{0.0f, 0.0f, 0.0f};
    for (int k = 0; k < 2; ++k) {
        // Periods are products of lacunarities: 1/4096 of a period tells octaves apart, and
        // the rounding absorbs the last bits of how the product was formed.
        const auto key = static_cast<uint64_t>(std::llround(std::fabs(domain[k]) * 4096.0));
        const uint64_t h = noise::mix64((uint64_t{seed} << 32) ^ (key << 1) ^ static_cast<uint64_t>(k) ^
                                        0x9e3779b97f4a7c15ULL);
        shift[k] = static_cast<float>(h >> 40) * (1.0f / 16777216.0f);  // 24 bits: exact in float
    }
    return shift;
}

/// Whether two Perlin lattices' parameters are the same (periods, frequency and shift).
inline bool same_lattice(const noise::PerlinParams& a, const noise::PerlinParams& b) {
    return a.period == b.period && a.offset == b.offset && a.frequency == b.frequency;
}

/// Perlin lattices of one node, those that differ only in their shift (lattice_shift)
/// sharing tables: the octaves of a graph that does not tile all have 256-cell periods, and
/// one set of tables keeps them in cache.
class PerlinLatticeSet {
public:
    /// Adds the lattice of `seed` and `params`; returns its index.
    size_t add(uint32_t seed, const noise::PerlinParams& params) {
        for (const Built& b : m_built)
            if (b.seed == seed && b.lattice->params().period == params.period &&
                b.lattice->params().frequency == params.frequency &&
                b.lattice->can_share_tables(params.offset)) {
                m_built.push_back({seed, std::make_unique<noise::PerlinLattice>(*b.lattice, params.offset)});
                return m_built.size() - 1;
            }
        m_built.push_back({seed, std::make_unique<noise::PerlinLattice>(seed, params)});
        return m_built.size() - 1;
    }
    const noise::PerlinLattice& operator[](size_t i) const { return *m_built[i].lattice; }

    /// The bytes of tables lattices of these (seed, params) hold, shared tables counted once.
    static size_t table_bytes(const std::vector<std::pair<uint32_t, noise::PerlinParams>>& lattices) {
        size_t bytes = 0;
        for (size_t i = 0; i < lattices.size(); ++i) {
            bool shared = false;
            for (size_t j = 0; j < i && !shared; ++j)
                shared = lattices[j].first == lattices[i].first &&
                         lattices[j].second.period == lattices[i].second.period &&
                         lattices[j].second.frequency == lattices[i].second.frequency &&
                         std::floor(lattices[j].second.offset[2]) == std::floor(lattices[i].second.offset[2]);
            if (!shared) bytes += noise::PerlinLattice::table_bytes(lattices[i].second.period);
        }
        return bytes;
    }

private:
    struct Built {
        uint32_t seed;
        std::unique_ptr<noise::PerlinLattice> lattice;
    };
    std::vector<Built> m_built;
};

/// The frequency a node uses on `axis`: in a tileable graph rounded to whole cells, and with
/// `even_rows` (2D simplex noise, whose rows repeat in pairs) to an even number in y.
inline double used_frequency(const NodeArgs& a, double f, int axis, bool even_rows = false) {
    if (!a.tileable) return f;
    const double t = tiling_frequency(f);
    if (axis == 1 && even_rows && t != 0.0)
        return std::copysign(std::max(2.0, 2.0 * std::round(std::fabs(f) / 2.0)), f);
    return t;
}

/// Warns when a tileable graph rounds the `frequency` field, saying to what. `what` names
/// the thing that tiles ("the texture", "the warp").
inline void warn_if_frequency_rounded(const NodeArgs& a, NodeReporter& r, bool even_rows = false,
                                      const std::string& what = "the texture") {
    const auto f = a.vector("frequency");
    auto used = [&](int k) { return used_frequency(a, f[k], k, even_rows); };
    bool rounded = false;
    for (int k = 0; k < 3; ++k) rounded = rounded || used(k) != f[k];
    if (!rounded) return;
    std::string to;
    for (int k = 0; k < 3; ++k) to += (k ? ", " : "") + format_field_number(used(k));
    // One number when the field was one number (and stays one: 2D rows may round apart).
    const bool same = f[0] == f[1] && f[1] == f[2] && used(0) == used(1) && used(1) == used(2);
    const std::string why = even_rows && used(1) != tiling_frequency(f[1])
                                ? " (y to an even number: the 2D lattice's rows repeat in pairs)"
                                : "";
    r.warning("frequency", "is rounded to " + (same ? format_field_number(used(0)) : "[" + to + "]") +
                               " so that " + what + " tiles" + why + " (set \"tileable\": false to keep it)");
}

/// For a tileable graph with a table-based lattice (at most 256 cells): fails when the
/// `frequency` field is beyond the tables, else warns when it is rounded.
inline void check_tiling_frequency(const NodeArgs& a, NodeReporter& r,
                                   const std::string& what = "the texture") {
    if (!a.tileable) return;
    const auto f = a.vector("frequency");
    for (int k = 0; k < 3; ++k) {
        if (std::fabs(tiling_frequency(f[k])) > noise::kMaxPeriod) {
            r.error("frequency",
                    "must be in [-256, 256] in a tileable graph (the lattice repeats every 256 cells), got " +
                        format_field_number(f[k]));
            return;
        }
    }
    warn_if_frequency_rounded(a, r, false, what);
}

}  // namespace texgraph
