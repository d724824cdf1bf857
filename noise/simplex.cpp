#include "noise/simplex.hpp"

#include <cmath>

#include "noise/perlin.hpp"

namespace texgraph::noise {

double simplex_reference(uint32_t seed, double x, double y, double z, const std::array<int, 3>& period) {
    x = sanitize_lattice(x);
    y = sanitize_lattice(y);
    z = sanitize_lattice(z);
    const uint32_t key = seed_key(seed);
    // Lattice points in doubled coordinates (a, b, c), all of one parity; those within the
    // kernel radius sqrt(0.5) < 0.71 of p.
    auto range = [](double v, int64_t& lo, int64_t& hi) {
        lo = static_cast<int64_t>(std::floor(2.0 * (v - 0.71)));
        hi = static_cast<int64_t>(std::ceil(2.0 * (v + 0.71)));
    };
    int64_t a0, a1, b0, b1, c0, c1;
    range(x, a0, a1);
    range(y, b0, b1);
    range(z, c0, c1);
    double sum = 0.0;
    for (int64_t a = a0; a <= a1; ++a)
        for (int64_t b = b0; b <= b1; ++b)
            for (int64_t c = c0; c <= c1; ++c) {
                if (((a - b) & 1) != 0 || ((a - c) & 1) != 0) continue;
                const double dx = x - 0.5 * a, dy = y - 0.5 * b, dz = z - 0.5 * c;
                const double t = 0.5 - (dx * dx + dy * dy + dz * dz);
                if (t <= 0.0) continue;
                const uint32_t h = lattice_hash(key, wrap_index(a, 2 * int64_t{period[0]}),
                                                wrap_index(b, 2 * int64_t{period[1]}),
                                                wrap_index(c, 2 * int64_t{period[2]}));
                sum += (t * t) * (t * t) * perlin_grad(static_cast<int>(h >> 28), dx, dy, dz);
            }
    return sum * kSimplexScale;
}

}  // namespace texgraph::noise
