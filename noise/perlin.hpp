#pragma once
// Ken Perlin's improved noise (SIGGRAPH 2002), plain and periodic, scalar and in blocks.
//
// Common promises of this header:
// - Values lie in [-1, 1]. (The 12-edge gradient set bounds |noise| by 1; in practice the
//   extremes are about ±0.97 and the standard deviation about 0.27 in 3D.)
// - Seed 0 uses Perlin's own permutation table, so improved_noise() reproduces his
//   published reference implementation: improved_noise(3.14, 42, 7) = 0.13691995878400012.
//   Any other seed uses a Fisher-Yates shuffle of 0..255 driven by SplitMix64(mix64(seed)).
// - The lattice repeats every 256 cells on each axis (as Perlin's does). A periodic variant
//   repeats every `period` cells instead, for integer periods in [1, 256].
// - Everything is a pure function of its arguments and thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "noise/simd.hpp"

namespace texgraph::noise {

/// The largest lattice period the tables support: Perlin's table has 256 entries.
inline constexpr int kMaxPeriod = 256;

/// A permutation of 0..255, doubled to 512 entries so that p[a + b] needs no wrap.
struct Permutation {
    std::array<uint8_t, 512> p;
};

/// Perlin's table for seed 0; otherwise a Fisher-Yates shuffle of 0..255 drawn from
/// SplitMix64 seeded with mix64(seed) (noise/hash.hpp).
Permutation make_permutation(uint32_t seed);

/// Perlin's reference improved noise, in double, seed 0. Bit-for-bit his Java code.
double improved_noise(double x, double y, double z);

/// Improved noise with a given permutation and integer lattice periods in [1, 256]
/// (256 on an axis gives the plain noise on that axis). Double precision: the reference
/// against which the block kernels are tested.
double improved_noise(const Permutation& perm, double x, double y, double z,
                      const std::array<int, 3>& period = {256, 256, 256});

/// Perlin's gradient function: dot product of (x, y, z) with gradient number `hash & 15`.
double perlin_grad(int hash, double x, double y, double z);

/// What a block evaluation computes at each point p:
///   noise(frequency * p + offset), with lattice periods `period`.
struct PerlinParams {
    std::array<float, 3> frequency{1.0f, 1.0f, 1.0f};
    std::array<float, 3> offset{0.0f, 0.0f, 0.0f};
    std::array<int, 3> period{kMaxPeriod, kMaxPeriod, kMaxPeriod};
};

/// Tables for evaluating one seeded, periodic noise in blocks. Built once (a few hundred
/// microseconds), then read-only and shared between threads.
///
/// The lattice hash p[p[p[X]+Y]+Z] is precomputed per cell so that a vector of samples
/// needs one gather in 2D and five in 3D. Cells are indexed 0..period inclusive (cell
/// `period` repeats cell 0), which lets the kernels wrap coordinates without fix-ups:
/// - xy_quad[Y * row() + X]: bytes p[p[X']+Y'] for the four corners (X,Y), (X+1,Y),
///   (X,Y+1), (X+1,Y+1), with X+1 and Y+1 taken modulo the period;
/// - z_pair[Z * 256 + t]: the gradient numbers p[t+Z] & 15 and (p[t+Z+1] & 15) << 4;
/// - face[Y * row() + X]: for the plane z = face_z, the four corners' gradient numbers
///   as nibbles (the fast path of 2D bakes, where only one z face contributes).
class PerlinLattice {
public:
    /// Periods outside [1, 256] are clamped; a non-finite or huge offset.z (beyond 2^30
    /// cells) disables the 2D fast path.
    PerlinLattice(uint32_t seed, const PerlinParams& params);

    /// `tables`' lattice (seed, periods, frequency) at another offset, sharing its tables:
    /// for lattices that differ only in their shift (the octaves of a fractal). offset.z
    /// must be in the same integer cell as tables' (the face plane is shared).
    PerlinLattice(const PerlinLattice& tables, const std::array<float, 3>& offset);

    /// Whether a lattice at `offset` can share this one's tables.
    bool can_share_tables(const std::array<float, 3>& offset) const;

    /// Bytes of tables a lattice with these periods holds.
    static size_t table_bytes(const std::array<int, 3>& period);

    const PerlinParams& params() const { return m_params; }
    const Permutation& permutation() const { return m_perm; }

    /// If every point of a block has z == z_value, can the 2D fast path be used?
    /// True when frequency.z * z_value + offset.z is the integer plane the face table holds.
    bool planar_fast_path(float z_value) const;

    /// Entries per table row: period_x + 1.
    int row() const { return m_params.period[0] + 1; }
    const uint32_t* xy_quad() const { return m_tables->xy_quad.data(); }
    const uint32_t* z_pair() const { return m_tables->z_pair.data(); }
    const uint32_t* face() const { return m_tables->face.data(); }
    float face_z() const { return m_face_z; }
    /// The face plane's cell, wrapped into [0, period_z).
    int face_cell() const { return m_face_cell; }

private:
    PerlinParams m_params;
    Permutation m_perm;
    struct Tables {
        std::vector<uint32_t> xy_quad, z_pair, face;
    };
    std::shared_ptr<const Tables> m_tables;  // read-only once built, shared by offsets
    float m_face_z = 0.0f;
    bool m_has_face = false;
    int m_face_cell = 0;
};

/// Evaluates noise at n points given in structure-of-arrays form: out[i] = noise at
/// scale * (x[i], y[i], z[i]) under lattice.params(), that is at lattice coordinates
/// frequency * scale * p + offset. Uses the widest instruction set of this CPU (chosen once
/// at run time). n must be a multiple of kBlockGranule; the arrays need no alignment. Each
/// output depends only on its own point: the result of a point never depends on n, on its
/// position in the arrays or on the thread. Any input is safe (NaN, huge values); precision
/// is that of float lattice coordinates (exact wrapping up to about 4 million cells).
void perlin_block(const PerlinLattice& lattice, const float* x, const float* y, const float* z, size_t n,
                  float* out, float scale = 1.0f);

/// The same where every z equals z_value: uses the one-face 2D path when
/// lattice.planar_fast_path(scale * z_value), and gives the same values as perlin_block
/// otherwise.
void perlin_block_planar(const PerlinLattice& lattice, const float* x, const float* y, float z_value,
                         size_t n, float* out, float scale = 1.0f);

}  // namespace texgraph::noise
