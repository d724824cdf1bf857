#pragma once
// Cellular (Worley) noise in 3D: one jittered feature point per lattice cell, and the
// distances from a point to the nearest (F1) and second nearest (F2) feature points.
//
// Common promises of this header:
// - Cell (X, Y, Z) holds one feature point, at (X, Y, Z) + 0.5 + jitter * (r - 0.5) with r in
//   [0, 1)^3 drawn from the lattice hash (noise/lattice_hash.hpp) of the cell's indices,
//   wrapped modulo the period when periodic; so the point stays inside its cell for any
//   jitter in [0, 1] and the points repeat with the period. Each cell also has a random
//   value in [0, 1). Jitter 0 is the regular grid of cell centres.
// - Distances are in lattice cells, in the chosen metric; F1 and F2 are exact (see the
//   search argument in cellular_simd.cpp).
// - Everything is a pure function of its arguments and thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>

#include "noise/lattice_hash.hpp"

namespace texgraph::noise {

enum class CellularMetric { Euclidean, Manhattan, Chebyshev };

/// What a block evaluation writes.
enum class CellularOutput {
    F1,         // distance to the nearest feature point
    F2,         // distance to the second nearest
    F2MinusF1,  // F2 - F1: 0 on the cell borders (Voronoi edges), largest near the points
    CellValue,  // the random value in [0, 1) of the nearest point's cell (flat cells)
};

struct CellularParams {
    LatticeParams lattice;
    float jitter = 1.0f;  // in [0, 1]
    CellularMetric metric = CellularMetric::Euclidean;
    CellularOutput output = CellularOutput::F1;
};

/// The feature point of one cell and its value (in lattice coordinates).
struct FeaturePoint {
    std::array<double, 3> position{};
    double value = 0.0;
};

/// The feature point of cell (X, Y, Z) (unwrapped indices: periodic parameters wrap them
/// for the hash only). Tests brute-force F1 and F2 from it.
FeaturePoint cellular_feature_point(const CellularParams& params, int64_t X, int64_t Y, int64_t Z);

/// Distance of the vector (dx, dy, dz) in the metric.
double cellular_distance(CellularMetric metric, double dx, double dy, double dz);

struct CellularSample {
    double f1 = 0.0, f2 = 0.0;
    double value = 0.0;  // of the nearest point's cell
};

/// F1, F2 and the nearest cell's value at lattice coordinates (x, y, z), in double, with the
/// block kernels' cell search: the reference they are tested against.
CellularSample cellular_reference(const CellularParams& params, double x, double y, double z);

/// Evaluates params.output at n points in structure-of-arrays form: out[i] at lattice
/// coordinates frequency * scale * p + offset. Highway dynamic dispatch, as perlin_block;
/// n a multiple of kBlockGranule (noise/simd.hpp); each output depends only on its own
/// point; any input is safe.
void cellular_block(const CellularParams& params, const float* x, const float* y, const float* z, size_t n,
                    float* out, float scale = 1.0f);

/// The same where every z equals z_value (z broadcast, not loaded): bit-identical to
/// cellular_block with that z. A plane still cuts cells above and below, so the search
/// stays three-dimensional.
void cellular_block_planar(const CellularParams& params, const float* x, const float* y, float z_value,
                           size_t n, float* out, float scale = 1.0f);

// The 2D form: the noise of the plane itself, over the feature points of the cells (X, Y, 0)
// with their z ignored (cellular_feature_point's x and y), distances in x and y only. What
// 2D textures usually want: a slice of the volume noise shows cells of varied sizes, cut
// through above and below their points.

/// F1, F2 and the nearest cell's value of the 2D form at (x, y), in double.
CellularSample cellular2_reference(const CellularParams& params, double x, double y);

/// The 2D form in blocks: out[i] at lattice coordinates frequency * scale * (x[i], y[i]) +
/// offset. Same promises as cellular_block.
void cellular2_block(const CellularParams& params, const float* x, const float* y, size_t n, float* out,
                     float scale = 1.0f);

}  // namespace texgraph::noise
