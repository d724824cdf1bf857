#pragma once
// What the raster node tests share: a bake of a program's first output with every setting the
// bit-identity tests turn (threads, tile size, block size, region), and a comparison bit for bit.

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

#include <gtest/gtest.h>

#include <vector>

#include "bake/bake.hpp"
#include "graph/eval.hpp"
#include "image/image.hpp"

namespace texgraph::raster_test {

inline Image bake(const Program& p, int w, int h, int threads = 2, int tile = 64, size_t block = kMaxBlock,
                  std::array<int, 4> region = {0, 0, -1, -1}) {
    BakeOptions o;
    o.width = w;
    o.height = h;
    o.threads = threads;
    o.tile_size = tile;
    o.block_size = block;
    o.region = region;
    auto images = bake_2d(p, o);
    return std::move(images.at(0).image);
}

inline bool same_bits(const Image& a, const Image& b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

/// Bakes `o`'s volume (its whole depth N) in slabs of `step` slices and expects each slab's
/// bits to be those of the same slices of `whole` (the one-slab bake with the same options).
inline void expect_slabs_match(const Program& p, VolumeBakeOptions o, const std::vector<BakedVolume>& whole,
                               int step) {
    const int n = o.depth;
    const size_t slice = static_cast<size_t>(o.width) * o.height;
    std::vector<BakedVolume> slab;
    for (int z0 = 0; z0 < n; z0 += step) {
        o.z_begin = z0;
        o.z_end = std::min(n, z0 + step);
        bake_3d(p, o, slab);
        EXPECT_TRUE(std::equal(slab[0].volume.data(), slab[0].volume.data() + slice * (o.z_end - z0),
                               whole[0].volume.data() + slice * z0))
            << "slab at " << z0;
    }
}

}  // namespace texgraph::raster_test
