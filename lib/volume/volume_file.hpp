#pragma once
// Stored volumes read back for sampling: OpenVDB files (vdb.cpp) and slice atlases
// (atlas.cpp), densified into a Volume with its placement in world space.

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "image/volume.hpp"

namespace texgraph {

/// A dense volume and where its voxels lie: voxel (i, j, k)'s centre is at
/// origin + (i, j, k) * step in world space (axis-aligned; no rotation).
struct SampledVolume {
    Volume voxels;  // 1 channel (a float grid) or 3 (a colour grid), x fastest
    std::array<double, 3> origin{0, 0, 0};
    std::array<double, 3> step{1, 1, 1};
    std::string description;  // e.g. "grid 'density' of cloud.vdb, 64x64x64"
};

/// The most memory one loaded volume may take as dense floats (256 MiB: 400^3 floats or
/// 280^3 colours). Larger ones are refused before their voxels are read.
inline constexpr size_t kMaxSampledVolumeBytes = size_t{256} << 20;

/// Reads `path` by its extension: .vdb (grid `grid`; when empty, 'density' if the file has
/// one, else its first grid by name)
/// or a slice atlas image with its sidecar `path + ".json"`. Returns nullopt and sets
/// error (naming the file, without the path itself) when the file is missing, unreadable,
/// corrupt, not axis-aligned or larger than max_bytes as dense floats. Thread-safe.
std::optional<SampledVolume> read_volume_file(const std::string& path, const std::string& grid,
                                              size_t max_bytes, std::string& error);

}  // namespace texgraph
