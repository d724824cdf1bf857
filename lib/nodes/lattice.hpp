#pragma once
// Tiling arithmetic shared by the nodes that build periodic lattices (noises, warps).

#include <algorithm>
#include <cmath>
#include <string>

#include "graph/node_type.hpp"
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
