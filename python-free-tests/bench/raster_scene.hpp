#pragma once
// The scene of the rasterizer benchmarks (raster_bench.cpp) and of their llvmpipe peer
// (llvmpipe_bench.cpp): a 262 144-triangle sphere (512 meridians, 257 parallels), its
// closed parts (found once, as `texgraph preview` does), and a trilinear 1024^2 texture.

#include "image/image.hpp"
#include "mesh/mesh.hpp"
#include "raster/render.hpp"
#include "raster/sampler.hpp"

namespace texgraph::bench {

inline const Mesh& bench_sphere() {
    static const Mesh m = make_sphere(512, 257);  // 2 * 512 * 256 = 262144 triangles
    return m;
}

inline const ClosedParts& bench_closed() {
    static const ClosedParts closed = find_closed_parts(bench_sphere());
    return closed;
}

inline const Texture& bench_texture() {
    static const Texture t = [] {
        Image img(1024, 1024, 3);
        for (int y = 0; y < 1024; ++y)
            for (int x = 0; x < 1024; ++x) {
                float* p = img.pixel(x, y);
                const bool c = ((x >> 5) + (y >> 5)) & 1;
                p[0] = c ? 0.9f : 0.2f, p[1] = 0.5f, p[2] = (x ^ y) / 1023.0f;
            }
        return Texture(img, WrapMode::Repeat);
    }();
    return t;
}

}  // namespace texgraph::bench
