#pragma once
// 2D bakes: a Program evaluated at pixel centres, in parallel over strips of rows.
//
// Pixel (i, j) — i to the right, j downward, row 0 at the top — is evaluated at
// u = (i + 0.5) / W, v = (j + 0.5) / H, z = 0. Every pixel is a pure function of its
// coordinates, so the images are bit-identical for any thread count, tile size and block
// size.

#include <array>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "graph/program.hpp"
#include "image/image.hpp"
#include "image/volume.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {

struct StageNeed;  // graph/stage.hpp

struct BakeOptions {
    int width = 256;
    int height = 256;
    int threads = 0;  // 0: all cores
    /// The unit of parallel work holds about tile_size^2 pixels, as a strip of whole rows of
    /// the image (or region): blocks are then runs of consecutive pixels.
    int tile_size = 64;
    size_t block_size = kMaxBlock;  // points per evaluation block (rounded to the SIMD granule)
    /// Names of the outputs to bake, empty for all of them.
    std::vector<std::string> outputs;
    /// Bake only pixels [x0, x1) x [y0, y1) of the width x height grid (`--region`): the
    /// images are (x1 - x0) x (y1 - y0), their pixel (0, 0) the grid's pixel (x0, y0), each
    /// pixel the same bits as in the whole bake. x1 or y1 of -1: the grid's width or height.
    std::array<int, 4> region{0, 0, -1, -1};
    /// Band-limit the bake to its resolution: fractal nodes fade out the octaves finer than
    /// the pixel spacing (1 / min(width, height)) can carry. Used by mip re-bakes.
    bool band_limit = false;
    /// Called after each finished strip with (strips done, strips in all), from worker threads
    /// but never concurrently.
    std::function<void(size_t, size_t)> progress;
};

struct BakedImage {
    const ProgramOutput* output = nullptr;
    Image image;  // 1 channel for floats, 3 for colours; linear
};

/// Bakes the requested outputs. Throws std::invalid_argument for a size, region or output
/// name that is not valid (callers check these first to report them well).
std::vector<BakedImage> bake_2d(const Program& program, const BakeOptions& options);

/// The same into `dst`, reusing its images when their outputs and sizes already match
/// (repeated bakes then allocate nothing).
void bake_2d(const Program& program, const BakeOptions& options, std::vector<BakedImage>& dst);

/// The raster stages (graph/stage.hpp) a bake with these options computes before its pixels,
/// each with its buffers' bytes: for memory estimates (stage_memory, stage_memory_error).
/// Empty for a point-wise program. Throws as bake_2d for an output name it does not have.
std::vector<StageNeed> plan_bake_stages(const Program& program, const BakeOptions& options);

/// Where a bake made a value that is not finite (NaN or infinity), and which node made it.
struct NonFinite {
    const ProgramOutput* output = nullptr;
    int x = 0, y = 0;  // the pixel
    int node = -1;     // the program node that makes it from finite inputs; -1: a constant
    bool nan = true;   // NaN, or else an infinity
};

/// The first pixel (in row order, outputs in order) of `images` that is not finite, with
/// the node that produced it: the graph is evaluated again at that pixel and the first node
/// in evaluation order whose value there is not finite is the one that made it, since all
/// its inputs are finite. nullopt when every pixel is finite. `options` are the bake's (for
/// a region; pixels are then those of the whole grid); null: the images are whole bakes.
std::optional<NonFinite> find_non_finite(const Program& program, const std::vector<BakedImage>& images,
                                         const BakeOptions* options = nullptr);

struct BakedPyramid {
    const ProgramOutput* output = nullptr;
    MipPyramid pyramid;
};

/// Re-baked mip pyramids (`--mip-mode rebake`): level k of each requested output is the
/// graph baked at that level's size with band_limit on, so coarse levels hold only the
/// octaves their spacing can carry instead of filtered detail. Level 0 is band-limited too.
/// `progress` reports levels.
std::vector<BakedPyramid> bake_2d_pyramids(const Program& program, const BakeOptions& options);

/// 3D bakes: voxel (i, j, k) of W x H x D is evaluated at its centre
/// ((i + 0.5) / W, (j + 0.5) / H, (k + 0.5) / D) mapped into `bounds`
/// (x0, y0, z0, x1, y1, z1). Parallel over z slices; bit-identical for any thread count.
///
/// A slab [z_begin, z_end) bakes only those slices of the W x H x D volume, into volumes of
/// depth z_end - z_begin whose slice s is voxel k = z_begin + s, evaluated at exactly the
/// point where the whole bake evaluates it: baking a volume slab by slab gives the same
/// bits as baking it in one piece, with memory for one slab only.
struct VolumeBakeOptions {
    int width = 64;
    int height = 64;
    int depth = 64;
    std::array<double, 6> bounds{0, 0, 0, 1, 1, 1};
    int z_begin = 0;
    int z_end = -1;  // -1: depth
    int threads = 0;
    size_t block_size = kMaxBlock;
    std::vector<std::string> outputs;
    std::function<void(size_t, size_t)> progress;  // slices done, slices in all
};

struct BakedVolume {
    const ProgramOutput* output = nullptr;
    Volume volume;
};

/// The raster stages a 3D bake (of its slab) computes first; see plan_bake_stages above.
std::vector<StageNeed> plan_bake_stages(const Program& program, const VolumeBakeOptions& options);

/// Bakes the requested outputs into volumes, reusing `dst`'s when their outputs and sizes
/// match. Throws std::invalid_argument for a size, slab or output name that is not valid.
void bake_3d(const Program& program, const VolumeBakeOptions& options, std::vector<BakedVolume>& dst);

}  // namespace texgraph
