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

namespace {

// The 2D gradients: unit vectors at (k + 1/2) * 22.5 degrees.
std::array<double, 2> gradient2(uint32_t h) {
    const double a = (static_cast<double>(h >> 28) + 0.5) * (2.0 * M_PI / 16.0);
    return {std::cos(a), std::sin(a)};
}

}  // namespace

double simplex2_reference(uint32_t seed, double x, double y, const std::array<int, 2>& period) {
    x = sanitize_lattice(x);
    y = sanitize_lattice(y);
    const uint32_t key = seed_key(seed);
    // Lattice points (X2 / 2, j) with X2 = 2i - j (so X2 and j have one parity), within the
    // kernel radius sqrt(0.8) < 0.9 of p.
    const auto a0 = static_cast<int64_t>(std::floor(2.0 * (x - 0.9))),
               a1 = static_cast<int64_t>(std::ceil(2.0 * (x + 0.9)));
    const auto j0 = static_cast<int64_t>(std::floor(y - 0.9)), j1 = static_cast<int64_t>(std::ceil(y + 0.9));
    double sum = 0.0;
    for (int64_t j = j0; j <= j1; ++j)
        for (int64_t a = a0; a <= a1; ++a) {
            if (((a - j) & 1) != 0) continue;
            const double dx = x - 0.5 * a, dy = y - static_cast<double>(j);
            const double t = 0.8 - (dx * dx + dy * dy);
            if (t <= 0.0) continue;
            const uint32_t h =
                lattice_hash(key, wrap_index(a, 2 * int64_t{period[0]}), wrap_index(j, period[1]), 0);
            const auto g = gradient2(h);
            sum += (t * t) * (t * t) * (g[0] * dx + g[1] * dy);
        }
    return sum * kSimplex2Scale;
}

}  // namespace texgraph::noise
