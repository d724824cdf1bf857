#pragma once
// What every block kernel of texgraph::noise shares: the block granule and the choice of
// instruction set.
//
// Common principles:
// - Each kernel family (perlin, simplex, value, cellular, bombs) is compiled for every
//   instruction set Highway can target here, scalar included (Highway's dynamic dispatch);
//   each kernel runs the widest one this CPU allows, and simd_force_target() narrows that
//   choice for every family at once.
// - Block kernels take n points with n a multiple of kBlockGranule, so none runs a scalar tail.

#include <cstddef>
#include <vector>

namespace texgraph::noise {

/// Block lengths passed to the block kernels are multiples of this (the widest vector).
inline constexpr size_t kBlockGranule = 16;
/// n rounded up to a multiple of kBlockGranule: the length of a block of n points padded
/// for the kernels (the caller fills the padding, e.g. by repeating the last point).
constexpr size_t pad_to_granule(size_t n) { return (n + kBlockGranule - 1) / kBlockGranule * kBlockGranule; }

/// Names of the instruction sets compiled into the kernels and usable on this CPU, widest
/// first (e.g. "AVX3", "AVX2", "SSE4", "SSSE3", "EMU128").
std::vector<const char*> simd_targets_available();
/// The instruction set the kernels use now.
const char* simd_target_active();
/// Forces the kernels onto the i-th entry of simd_targets_available() (for tests and
/// benchmarks); -1 restores the automatic choice. Not thread-safe: call between bakes.
void simd_force_target(int index);

}  // namespace texgraph::noise
