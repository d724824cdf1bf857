#pragma once
// Tiling arithmetic shared by the nodes that build periodic lattices (noises, warps).

#include <algorithm>
#include <cmath>

#include "graph/node_type.hpp"
#include "noise/perlin.hpp"

namespace texgraph {

/// The frequency a tileable graph uses: the nearest integer, at least 1 (0 stays 0), so
/// that the unit square holds a whole number of lattice cells.
inline double tiling_frequency(double f) {
    if (f == 0.0) return 0.0;
    return std::copysign(std::max(1.0, std::round(std::fabs(f))), f);
}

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

/// For a tileable graph: warns when the vector field `field` (lattice cells per unit) is
/// rounded to whole cells, saying to what, and fails when it is beyond the 256-cell tables.
/// `what` names the thing that tiles ("the texture", "the warp").
inline void check_tiling_frequency(const NodeArgs& a, NodeReporter& r, const char* field = "frequency",
                                   const char* what = "the texture") {
    if (!a.tileable) return;
    const auto f = a.vector(field);
    bool rounded = false;
    for (int k = 0; k < 3; ++k) {
        const double t = tiling_frequency(f[k]);
        if (std::fabs(t) > noise::kMaxPeriod) {
            r.error(field,
                    "must be in [-256, 256] in a tileable graph (the lattice repeats every 256 cells), got " +
                        format_field_number(f[k]));
            return;
        }
        rounded = rounded || t != f[k];
    }
    if (!rounded) return;
    std::string to;
    for (int k = 0; k < 3; ++k) to += (k ? ", " : "") + format_field_number(tiling_frequency(f[k]));
    const bool same = f[0] == f[1] && f[1] == f[2];
    r.warning(field, "is rounded to " +
                         (same ? format_field_number(tiling_frequency(f[0])) : "[" + to + "]") + " so that " +
                         what + " tiles (set \"tileable\": false to keep it)");
}

}  // namespace texgraph
