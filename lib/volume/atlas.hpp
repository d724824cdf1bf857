#pragma once
// Engine formats for volumes: slice atlases and image stacks.
//
// A slice atlas is one 2D image holding the D slices of a W x H x D volume as W x H tiles
// in a near-square grid of `columns` x `rows`: slice k sits at column k % columns, row
// k / columns, counted from the top-left tile, left to right, then top to bottom (what
// Unreal's "Create Volume Texture" and Unity's 3D texture import read). Within a tile,
// pixel (i, j) is voxel (i, j, k): x to the right, y downward, as in a 2D bake. Unused
// tiles are 0. A sidecar JSON beside the image (`atlas.png.json`) records the layout.
//
// An image stack writes slice k to its own file: `name.z0042.exr` for `name.exr`.

#include <array>
#include <optional>
#include <string>

#include "image/image.hpp"
#include "image/volume.hpp"
#include "volume/volume_file.hpp"

namespace texgraph {

struct AtlasLayout {
    int tile_width = 0, tile_height = 0, columns = 0, rows = 0, slices = 0;

    /// The near-square grid for `depth` slices: columns = ceil(sqrt(depth)),
    /// rows = ceil(depth / columns).
    static AtlasLayout for_volume(int width, int height, int depth);
    int width() const { return tile_width * columns; }
    int height() const { return tile_height * rows; }
    /// Top-left pixel of slice k's tile.
    int tile_x(int k) const { return (k % columns) * tile_width; }
    int tile_y(int k) const { return (k / columns) * tile_height; }
};

/// Copies the slices of `slab` (slices z0, z0 + 1, ... of the volume) into their tiles of
/// `atlas`, which is layout.width() x layout.height() with the slab's channel count.
void place_slices(const Volume& slab, int z0, const AtlasLayout& layout, Image& atlas);

/// What the sidecar JSON records.
struct AtlasSidecar {
    AtlasLayout layout;
    std::string image;        // the atlas file's name, without its folder
    std::string output;       // the graph output it holds
    std::string graph;        // the graph file's name
    std::string color_space;  // "srgb" (encoded in the file) or "linear"
    int channels = 1;
    std::array<double, 6> bounds{0, 0, 0, 1, 1, 1};
};

/// The sidecar's JSON text (keys: texgraph_atlas, image, output, graph, tile_width,
/// tile_height, columns, rows, slices, order, axes, color_space, channels, bounds).
std::string atlas_sidecar_text(const AtlasSidecar& s);
/// Where the sidecar of an atlas goes: the atlas path + ".json".
std::string atlas_sidecar_path(const std::string& atlas_path);
/// The file of slice k of a stack of `depth` slices: "name.exr" -> "name.z0042.exr"
/// (at least 4 digits; more when depth needs them).
std::string stack_slice_path(const std::string& path, int k, int depth);

/// Reads an atlas image and its sidecar into a dense volume placed in the sidecar's
/// bounds (sRGB atlases are decoded to linear). See read_volume_file for errors.
std::optional<SampledVolume> read_atlas(const std::string& path, size_t max_bytes, std::string& error);

}  // namespace texgraph
