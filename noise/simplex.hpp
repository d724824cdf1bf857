#pragma once
// Simplex noise in 3D on the body-centred cubic lattice, plain and periodic, in blocks.
//
// The lattice is the one of Gustavson and McEwan's psrdnoise (JCGT 2022): the points of
// Z^3 and of Z^3 + (1/2, 1/2, 1/2), split into congruent tetrahedra by skewing with
// M = [[0,1,1],[1,0,1],[1,1,0]] (u = y + z, v = x + z, w = x + y) and sorting the fractions
// of (u, v, w), as Perlin's simplex noise does with its own skew. Unlike Perlin's skewed
// grid, this lattice is axis-aligned and invariant under every integer translation, so the
// noise repeats with any integer period on each axis: wrapping the lattice points' (doubled)
// coordinates before hashing is enough, no rounding of the period beyond an integer. A 2D
// bake is the z = 0 slice of the same volume.
//
// Each lattice point q contributes (0.5 - |p - q|^2)^4 (g_q . (p - q)) where positive; 0.5
// is the squared distance from a vertex to the opposite face of its tetrahedra, so a point
// only ever sees the four vertices of its own tetrahedron and the sum is C^2 continuous.
// Gradients g_q are Perlin's twelve cube-edge vectors (of length sqrt 2), picked by the top
// four bits of the lattice hash (noise/lattice_hash.hpp) of q's doubled coordinates.
//
// Common promises: values lie in [-1, 1]. The largest |value| is about 0.9989: one vertex
// at distance sqrt(0.5 / 9) along its gradient gives (4/9)^4 sqrt(2) sqrt(0.5 / 9) * scale,
// and a search over every gradient choice of a tetrahedron's four vertices finds no more.
// The standard deviation is about 0.39 and the mean 0 (the gradient set is symmetric).
// Everything is a pure function of its arguments and thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>

#include "noise/lattice_hash.hpp"

namespace texgraph::noise {

/// Multiplies the raw sum of the vertex contributions.
inline constexpr double kSimplexScale = 76.8;

// 2D simplex noise on psrdnoise's 2D lattice: rows of points one cell apart at every
// integer y, each row shifted by half a cell from the last, so that the lattice points are
// (i - j/2, j) and the triangles (half cells of the skewed grid u = x + y/2, v = y) are
// isosceles with base and height 1, slightly taller than equilateral. That keeps the rows
// on integer y: the lattice repeats with any integer period in x and any even period in y
// (an odd one would shift the rows by half a cell), and only those tile. Each point
// contributes (0.8 - r^2)^4 (g . d), 0.8 being the squared height from a vertex of the base
// to the opposite side, with g one of 16 unit vectors at angles (k + 1/2) 22.5 degrees
// picked by the top four bits of the lattice hash of the point's doubled x and its row.
// Values lie in [-1, 1]: a search over every gradient choice of a triangle's vertices puts
// the largest at 0.9926 (two base vertices pulling together); the mean is 0.

/// Multiplies the raw sum of the 2D vertex contributions.
inline constexpr double kSimplex2Scale = 11.0;

/// 2D simplex noise at lattice coordinates (x, y), in double, by brute force over every
/// lattice point within the kernel radius. `period`: cells per period in x and y (y even;
/// 0 for none).
double simplex2_reference(uint32_t seed, double x, double y, const std::array<int, 2>& period = {});

/// The 2D noise in blocks: out[i] at lattice coordinates frequency * scale * (x[i], y[i]) +
/// offset (z components of the parameters unused). Same promises as simplex_block.
void simplex2_block(const LatticeParams& params, const float* x, const float* y, size_t n, float* out,
                    float scale = 1.0f);

/// Simplex noise at lattice coordinates (x, y, z), in double precision, by brute force: the
/// sum over every lattice point within the kernel's radius, found without the tetrahedra.
/// The reference the block kernels are tested against. `period`: lattice cells per period
/// on each axis, 0 for none.
double simplex_reference(uint32_t seed, double x, double y, double z, const std::array<int, 3>& period = {});

/// Evaluates simplex noise at n points given in structure-of-arrays form: out[i] = noise at
/// lattice coordinates frequency * scale * p + offset under `params`. Uses the widest
/// instruction set of this CPU (Highway dynamic dispatch, as perlin_block). n must be a
/// multiple of kBlockGranule (noise/simd.hpp); arrays need no alignment. Each output
/// depends only on its own point (never on n or the position in the arrays); any input is
/// safe (NaN or huge coordinates give finite values).
void simplex_block(const LatticeParams& params, const float* x, const float* y, const float* z, size_t n,
                   float* out, float scale = 1.0f);

/// The same where every z equals z_value (2D bakes): z is broadcast rather than loaded.
/// (Every vertex of a tetrahedron can contribute on a plane, so there is no face shortcut
/// as in Perlin's noise.) Bit-identical to simplex_block with that z.
void simplex_block_planar(const LatticeParams& params, const float* x, const float* y, float z_value,
                          size_t n, float* out, float scale = 1.0f);

}  // namespace texgraph::noise
