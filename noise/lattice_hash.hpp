#pragma once
// The integer lattice hash shared by the hash-based noises (simplex, value, cellular, white
// noise): no tables, so any integer period works and a seed costs nothing to change.
//
// hash(X, Y, Z) = finalize(key + X * kHashX + Y * kHashY + Z * kHashZ) in 32-bit unsigned
// arithmetic, with key = low 32 bits of mix64(seed) and finalize = Chris Wellons' lowbias32.
// The linear combination takes distinct values on every cell of a 256^3 box and of a
// 4096^2 plane (checked exhaustively), and the finaliser is a bijection, so nearby cells
// never share a hash; it spreads neighbouring cells over all 32 bits. The block kernels compute the very
// same bits (tests compare them), so a seed reproduces across targets and builds.

#include <array>
#include <cmath>
#include <cstdint>

#include "noise/hash.hpp"

namespace texgraph::noise {

inline constexpr uint32_t kHashX = 0x8da6b343u;
inline constexpr uint32_t kHashY = 0xd8163841u;
inline constexpr uint32_t kHashZ = 0xcb1ab31fu;
/// Odd multipliers that draw further numbers from one hash (their high bits).
inline constexpr uint32_t kDrawY = 0x2c1b3c6du;
inline constexpr uint32_t kDrawZ = 0x297a2d39u;
inline constexpr uint32_t kDrawW = 0x9e3779b1u;

/// The largest lattice period the hash-based noises use: beyond it float lattice
/// coordinates cannot resolve a cell's fraction anyway.
inline constexpr int kMaxHashPeriod = 1 << 22;

/// lowbias32 (Wellons, "Hash function prospector", 2018): a bijective 32-bit mix.
constexpr uint32_t finalize32(uint32_t h) {
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}

/// The key a seed gives the lattice hash.
constexpr uint32_t seed_key(uint32_t seed) { return static_cast<uint32_t>(mix64(seed)); }

/// The hash of lattice cell (X, Y, Z) (already wrapped by the caller when periodic).
constexpr uint32_t lattice_hash(uint32_t key, int64_t X, int64_t Y, int64_t Z) {
    return finalize32(key + static_cast<uint32_t>(X) * kHashX + static_cast<uint32_t>(Y) * kHashY +
                      static_cast<uint32_t>(Z) * kHashZ);
}

/// The top 24 bits of h as a float in [0, 1).
constexpr double unit_from_hash(uint32_t h) { return static_cast<double>(h >> 8) * (1.0 / 16777216.0); }

/// c modulo period in [0, period); period <= 0 means no wrapping (c itself).
constexpr int64_t wrap_index(int64_t c, int64_t period) {
    if (period <= 0) return c;
    const int64_t m = c % period;
    return m < 0 ? m + period : m;
}

/// What the block kernels do to a lattice coordinate before anything else: NaN becomes 0
/// and the value is clamped to +-kLatticeLimit, so that every later conversion to int
/// (sums of three coordinates included) is defined. Precision is long gone at such
/// magnitudes; the output only has to stay finite.
inline constexpr float kLatticeLimit = 1e8f;
inline double sanitize_lattice(double v) {
    if (std::isnan(v)) return 0.0;
    return v < -kLatticeLimit ? -kLatticeLimit : (v > kLatticeLimit ? kLatticeLimit : v);
}

/// What a block evaluation of a hash-based noise computes at each point p: the noise at
/// lattice coordinates frequency * p + offset, repeating every `period` lattice cells on
/// each axis (0: not periodic; at most kMaxHashPeriod).
struct LatticeParams {
    std::array<float, 3> frequency{1.0f, 1.0f, 1.0f};
    std::array<float, 3> offset{0.0f, 0.0f, 0.0f};
    std::array<int, 3> period{0, 0, 0};
    uint32_t seed = 0;
};

}  // namespace texgraph::noise
