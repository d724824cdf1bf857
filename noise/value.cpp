#include "noise/value.hpp"

#include <cmath>

namespace texgraph::noise {

namespace {

double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
double lerp(double t, double a, double b) { return a + t * (b - a); }

}  // namespace

double value_lattice(uint32_t seed, int64_t X, int64_t Y, int64_t Z) {
    return 2.0 * unit_from_hash(lattice_hash(seed_key(seed), X, Y, Z)) - 1.0;
}

double value_reference(uint32_t seed, double x, double y, double z, const std::array<int, 3>& period) {
    const double p[3] = {sanitize_lattice(x), sanitize_lattice(y), sanitize_lattice(z)};
    int64_t c0[3], c1[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        const double fl = std::floor(p[a]);
        const auto c = static_cast<int64_t>(fl);
        c0[a] = wrap_index(c, period[a]);
        c1[a] = wrap_index(c + 1, period[a]);
        t[a] = fade(p[a] - fl);
    }
    auto v = [&](int i, int j, int k) {
        return value_lattice(seed, i ? c1[0] : c0[0], j ? c1[1] : c0[1], k ? c1[2] : c0[2]);
    };
    return lerp(t[2], lerp(t[1], lerp(t[0], v(0, 0, 0), v(1, 0, 0)), lerp(t[0], v(0, 1, 0), v(1, 1, 0))),
                lerp(t[1], lerp(t[0], v(0, 0, 1), v(1, 0, 1)), lerp(t[0], v(0, 1, 1), v(1, 1, 1))));
}

double white_reference(uint32_t seed, double x, double y, double z, const std::array<int, 3>& period) {
    const auto cell = [&](double v, int a) {
        return wrap_index(static_cast<int64_t>(std::floor(sanitize_lattice(v))), period[a]);
    };
    return unit_from_hash(lattice_hash(seed_key(seed), cell(x, 0), cell(y, 1), cell(z, 2)));
}

}  // namespace texgraph::noise
