#pragma once
// Value (lattice) noise and white noise: seeded random values at integer lattice cells.
//
// Common promises of this header:
// - Lattice values come from the lattice hash (noise/lattice_hash.hpp) of the cell's
//   indices, wrapped modulo the period when periodic.
// - Value noise interpolates the values at the eight corners of a point's cell with
//   Perlin's quintic fade 6t^5 - 15t^4 + 10t^3 (C^2 across cells). Corner values are
//   uniform in [-1, 1), so the noise lies in [-1, 1] (a convex combination) with mean 0.
// - White noise is the value of the cell itself, uniform in [0, 1): constant within a cell,
//   independent between cells.
// - Everything is a pure function of its arguments and thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>

#include "noise/lattice_hash.hpp"

namespace texgraph::noise {

/// The value of lattice point (X, Y, Z) (wrapped by the caller when periodic), in [-1, 1).
double value_lattice(uint32_t seed, int64_t X, int64_t Y, int64_t Z);

/// Value noise at lattice coordinates (x, y, z), in double: the reference of the block
/// kernels. `period`: lattice cells per period on each axis, 0 for none.
double value_reference(uint32_t seed, double x, double y, double z, const std::array<int, 3>& period = {});

/// Evaluates value noise at n points in structure-of-arrays form: out[i] at lattice
/// coordinates frequency * scale * p + offset. Highway dynamic dispatch, as perlin_block;
/// n a multiple of kBlockGranule (noise/simd.hpp); each output depends only on its own
/// point; any input is safe.
void value_block(const LatticeParams& params, const float* x, const float* y, const float* z, size_t n,
                 float* out, float scale = 1.0f);

/// The same where every z equals z_value, bit-identical to value_block with that z. When the
/// plane is the integer lattice plane z = offset.z (frequency.z * scale * z_value == 0, as
/// in 2D bakes) only the four corners of that face are read: the others have weight 0.
void value_block_planar(const LatticeParams& params, const float* x, const float* y, float z_value, size_t n,
                        float* out, float scale = 1.0f);

/// White noise at lattice coordinates (x, y, z): the uniform value in [0, 1) of the cell
/// floor(x, y, z), wrapped by `period` (0: none). Double precision reference.
double white_reference(uint32_t seed, double x, double y, double z, const std::array<int, 3>& period = {});

/// White noise at n points: out[i] = white value of the cell holding lattice coordinates
/// frequency * scale * p + offset. Highway dynamic dispatch, as value_block; n a multiple of
/// kBlockGranule; each output depends only on its own point; any input is safe.
void white_block(const LatticeParams& params, const float* x, const float* y, const float* z, size_t n,
                 float* out, float scale = 1.0f);

}  // namespace texgraph::noise
