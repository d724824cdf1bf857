#include "noise/perlin.hpp"

#include <cmath>
#include <numeric>

#include "noise/hash.hpp"

namespace texgraph::noise {

namespace {

// Ken Perlin's permutation, from his reference implementation of improved noise.
constexpr std::array<uint8_t, 256> kPerlinPermutation = {
    151, 160, 137, 91,  90,  15,  131, 13,  201, 95,  96,  53,  194, 233, 7,   225, 140, 36,  103, 30,
    69,  142, 8,   99,  37,  240, 21,  10,  23,  190, 6,   148, 247, 120, 234, 75,  0,   26,  197, 62,
    94,  252, 219, 203, 117, 35,  11,  32,  57,  177, 33,  88,  237, 149, 56,  87,  174, 20,  125, 136,
    171, 168, 68,  175, 74,  165, 71,  134, 139, 48,  27,  166, 77,  146, 158, 231, 83,  111, 229, 122,
    60,  211, 133, 230, 220, 105, 92,  41,  55,  46,  245, 40,  244, 102, 143, 54,  65,  25,  63,  161,
    1,   216, 80,  73,  209, 76,  132, 187, 208, 89,  18,  169, 200, 196, 135, 130, 116, 188, 159, 86,
    164, 100, 109, 198, 173, 186, 3,   64,  52,  217, 226, 250, 124, 123, 5,   202, 38,  147, 118, 126,
    255, 82,  85,  212, 207, 206, 59,  227, 47,  16,  58,  17,  182, 189, 28,  42,  223, 183, 170, 213,
    119, 248, 152, 2,   44,  154, 163, 70,  221, 153, 101, 155, 167, 43,  172, 9,   129, 22,  39,  253,
    19,  98,  108, 110, 79,  113, 224, 232, 178, 185, 112, 104, 218, 246, 97,  228, 251, 34,  242, 193,
    238, 210, 144, 12,  191, 179, 162, 241, 81,  51,  145, 235, 249, 14,  239, 107, 49,  192, 214, 31,
    181, 199, 106, 157, 184, 84,  204, 176, 115, 121, 50,  45,  127, 4,   150, 254, 138, 236, 205, 93,
    222, 114, 67,  29,  24,  72,  243, 141, 128, 195, 78,  66,  215, 61,  156, 180};

double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
double lerp(double t, double a, double b) { return a + t * (b - a); }

int wrap(int v, int period) {
    const int m = v % period;
    return m < 0 ? m + period : m;
}

int clamp_period(int p) { return p < 1 ? 1 : (p > kMaxPeriod ? kMaxPeriod : p); }

}  // namespace

Permutation make_permutation(uint32_t seed) {
    std::array<uint8_t, 256> base{};
    if (seed == 0) {
        base = kPerlinPermutation;
    } else {
        std::iota(base.begin(), base.end(), uint8_t{0});
        // Fisher-Yates from the top, as in Knuth's Algorithm P.
        SplitMix64 rng(mix64(seed));
        for (uint32_t i = 255; i > 0; --i) {
            const uint32_t j = rng.below(i + 1);
            std::swap(base[i], base[j]);
        }
    }
    Permutation perm{};
    for (int i = 0; i < 512; ++i) perm.p[i] = base[i & 255];
    return perm;
}

double perlin_grad(int hash, double x, double y, double z) {
    const int h = hash & 15;
    const double u = h < 8 ? x : y;
    const double v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
}

double improved_noise(double x, double y, double z) {
    static const Permutation perm = make_permutation(0);
    const auto& p = perm.p;
    if (!(std::fabs(x) < 2e9 && std::fabs(y) < 2e9 && std::fabs(z) < 2e9))
        return 0.0;  // NaN, inf, int overflow
    const int X = static_cast<int>(std::floor(x)) & 255;
    const int Y = static_cast<int>(std::floor(y)) & 255;
    const int Z = static_cast<int>(std::floor(z)) & 255;
    x -= std::floor(x);
    y -= std::floor(y);
    z -= std::floor(z);
    const double u = fade(x), v = fade(y), w = fade(z);
    const int A = p[X] + Y, AA = p[A] + Z, AB = p[A + 1] + Z;
    const int B = p[X + 1] + Y, BA = p[B] + Z, BB = p[B + 1] + Z;
    return lerp(
        w,
        lerp(v, lerp(u, perlin_grad(p[AA], x, y, z), perlin_grad(p[BA], x - 1, y, z)),
             lerp(u, perlin_grad(p[AB], x, y - 1, z), perlin_grad(p[BB], x - 1, y - 1, z))),
        lerp(v, lerp(u, perlin_grad(p[AA + 1], x, y, z - 1), perlin_grad(p[BA + 1], x - 1, y, z - 1)),
             lerp(u, perlin_grad(p[AB + 1], x, y - 1, z - 1), perlin_grad(p[BB + 1], x - 1, y - 1, z - 1))));
}

double improved_noise(const Permutation& perm, double x, double y, double z,
                      const std::array<int, 3>& period) {
    const auto& p = perm.p;
    if (!(std::fabs(x) < 2e9 && std::fabs(y) < 2e9 && std::fabs(z) < 2e9))
        return 0.0;  // NaN, inf, int overflow
    const int px = clamp_period(period[0]), py = clamp_period(period[1]), pz = clamp_period(period[2]);
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    // Lattice cells wrap with the period; then the usual Perlin hash of the wrapped cell.
    const int X0 = wrap(static_cast<int>(fx), px), X1 = wrap(X0 + 1, px);
    const int Y0 = wrap(static_cast<int>(fy), py), Y1 = wrap(Y0 + 1, py);
    const int Z0 = wrap(static_cast<int>(fz), pz), Z1 = wrap(Z0 + 1, pz);
    x -= fx;
    y -= fy;
    z -= fz;
    auto h = [&](int X, int Y, int Z) { return p[p[p[X] + Y] + Z]; };
    const double u = fade(x), v = fade(y), w = fade(z);
    return lerp(
        w,
        lerp(v, lerp(u, perlin_grad(h(X0, Y0, Z0), x, y, z), perlin_grad(h(X1, Y0, Z0), x - 1, y, z)),
             lerp(u, perlin_grad(h(X0, Y1, Z0), x, y - 1, z), perlin_grad(h(X1, Y1, Z0), x - 1, y - 1, z))),
        lerp(v, lerp(u, perlin_grad(h(X0, Y0, Z1), x, y, z - 1), perlin_grad(h(X1, Y0, Z1), x - 1, y, z - 1)),
             lerp(u, perlin_grad(h(X0, Y1, Z1), x, y - 1, z - 1),
                  perlin_grad(h(X1, Y1, Z1), x - 1, y - 1, z - 1))));
}

PerlinLattice::PerlinLattice(uint32_t seed, const PerlinParams& params)
    : m_params(params), m_perm(make_permutation(seed)) {
    for (int& p : m_params.period) p = clamp_period(p);
    const int px = m_params.period[0], py = m_params.period[1], pz = m_params.period[2];
    const auto& p = m_perm.p;
    auto t2 = [&](int X, int Y) { return static_cast<uint32_t>(p[p[X] + Y]); };

    // Rows and columns run over 0..period inclusive; entry `period` repeats entry 0.
    const int rx = px + 1;
    auto tables = std::make_shared<Tables>();
    auto& xy_quad = tables->xy_quad;
    auto& z_pair = tables->z_pair;
    auto& face = tables->face;
    xy_quad.resize(static_cast<size_t>(rx) * (py + 1));
    for (int Yc = 0; Yc <= py; ++Yc) {
        const int Y = Yc % py, Y1 = (Y + 1) % py;
        for (int Xc = 0; Xc <= px; ++Xc) {
            const int X = Xc % px, X1 = (X + 1) % px;
            xy_quad[static_cast<size_t>(Yc) * rx + Xc] =
                t2(X, Y) | (t2(X1, Y) << 8) | (t2(X, Y1) << 16) | (t2(X1, Y1) << 24);
        }
    }

    z_pair.resize(static_cast<size_t>(256) * (pz + 1));
    for (int Zc = 0; Zc <= pz; ++Zc) {
        const int Z = Zc % pz, Z1 = (Z + 1) % pz;
        for (int t = 0; t < 256; ++t)
            z_pair[static_cast<size_t>(Zc) * 256 + t] =
                static_cast<uint32_t>(p[t + Z] & 15) | (static_cast<uint32_t>(p[t + Z1] & 15) << 4);
    }

    // The face used by 2D bakes: the lattice plane z = offset.z when that is an integer.
    const float oz = m_params.offset[2];
    m_has_face = std::isfinite(oz) && std::fabs(oz) < 1073741824.0f;
    m_face_z = m_has_face ? std::floor(oz) : 0.0f;
    const int Zf = wrap(static_cast<int>(m_face_z), pz);
    m_face_cell = Zf;
    face.resize(static_cast<size_t>(rx) * (py + 1));
    for (int Yc = 0; Yc <= py; ++Yc) {
        const int Y = Yc % py, Y1 = (Y + 1) % py;
        for (int Xc = 0; Xc <= px; ++Xc) {
            const int X = Xc % px, X1 = (X + 1) % px;
            auto g = [&](int a, int b) { return static_cast<uint32_t>(p[p[p[a] + b] + Zf] & 15); };
            face[static_cast<size_t>(Yc) * rx + Xc] =
                g(X, Y) | (g(X1, Y) << 4) | (g(X, Y1) << 8) | (g(X1, Y1) << 12);
        }
    }
    m_tables = std::move(tables);
}

PerlinLattice::PerlinLattice(const PerlinLattice& tables, const std::array<float, 3>& offset)
    : PerlinLattice(tables) {
    m_params.offset = offset;
}

bool PerlinLattice::can_share_tables(const std::array<float, 3>& offset) const {
    const float oz = offset[2];
    const bool has_face = std::isfinite(oz) && std::fabs(oz) < 1073741824.0f;
    return has_face == m_has_face && (!has_face || std::floor(oz) == m_face_z);
}

bool PerlinLattice::planar_fast_path(float z_value) const {
    const float lattice_z = m_params.frequency[2] * z_value + m_params.offset[2];
    return m_has_face && lattice_z == m_face_z;
}

size_t PerlinLattice::table_bytes(const std::array<int, 3>& period) {
    const size_t px = static_cast<size_t>(clamp_period(period[0])),
                 py = static_cast<size_t>(clamp_period(period[1])),
                 pz = static_cast<size_t>(clamp_period(period[2]));
    // xy_quad and face: (px + 1)(py + 1) each; z_pair: 256 (pz + 1); 4 bytes an entry.
    return 4 * (2 * (px + 1) * (py + 1) + 256 * (pz + 1));
}

}  // namespace texgraph::noise
