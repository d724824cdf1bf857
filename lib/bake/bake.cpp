#include "bake/bake.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "noise/perlin.hpp"

namespace texgraph {

std::vector<BakedImage> bake_2d(const Program& program, const BakeOptions& options) {
    const int W = options.width, H = options.height;
    if (W <= 0 || H <= 0) throw std::invalid_argument("bake size must be positive");
    const int tile = std::max(1, options.tile_size);
    // Blocks are multiples of the SIMD granule so kernels never run a scalar tail.
    const size_t granule = noise::kBlockGranule;
    size_t block = std::clamp<size_t>(options.block_size, granule, kMaxBlock);
    block -= block % granule;

    std::vector<BakedImage> result;
    for (const auto& o : program.outputs()) {
        if (!options.outputs.empty() &&
            std::find(options.outputs.begin(), options.outputs.end(), o.name) == options.outputs.end())
            continue;
        result.push_back({&o, Image(W, H, channel_count(o.type))});
    }
    for (const auto& name : options.outputs)
        if (!program.output(name)) throw std::invalid_argument("the graph has no output '" + name + "'");

    const int tiles_x = (W + tile - 1) / tile, tiles_y = (H + tile - 1) / tile;
    const size_t tile_count = static_cast<size_t>(tiles_x) * tiles_y;
    std::atomic<size_t> done{0};
    std::mutex progress_mutex;

    struct ThreadState {
        explicit ThreadState(const Program& p) : ctx(p) {}
        EvalContext ctx;
        alignas(64) float x[kMaxBlock];
        alignas(64) float y[kMaxBlock];
        alignas(64) float z[kMaxBlock] = {};
        int px[kMaxBlock];
        int py[kMaxBlock];
    };
    tbb::enumerable_thread_specific<std::unique_ptr<ThreadState>> states(
        [&] { return std::make_unique<ThreadState>(program); });

    auto bake_tile = [&](size_t t) {
        ThreadState& s = *states.local();
        const int x0 = static_cast<int>(t % tiles_x) * tile, y0 = static_cast<int>(t / tiles_x) * tile;
        const int x1 = std::min(W, x0 + tile), y1 = std::min(H, y0 + tile);
        const size_t tw = static_cast<size_t>(x1 - x0);
        const size_t points = tw * static_cast<size_t>(y1 - y0);
        for (size_t first = 0; first < points; first += block) {
            const size_t n = std::min(block, points - first);
            for (size_t k = 0; k < n; ++k) {
                const int i = x0 + static_cast<int>((first + k) % tw);
                const int j = y0 + static_cast<int>((first + k) / tw);
                s.px[k] = i;
                s.py[k] = j;
                s.x[k] = (static_cast<float>(i) + 0.5f) / static_cast<float>(W);
                s.y[k] = (static_cast<float>(j) + 0.5f) / static_cast<float>(H);
            }
            // Pad to the granule by repeating the last point; padded results are dropped.
            const size_t padded = (n + granule - 1) / granule * granule;
            for (size_t k = n; k < padded; ++k) {
                s.x[k] = s.x[n - 1];
                s.y[k] = s.y[n - 1];
            }
            Block b;
            b.x = s.x;
            b.y = s.y;
            b.z = s.z;
            b.n = padded;
            b.id = s.ctx.new_block_id();
            b.z_const = true;
            b.z_value = 0.0f;
            for (auto& r : result) {
                const Value v = s.ctx.input(r.output->source, b);
                const int nc = r.image.channels();
                for (int c = 0; c < nc; ++c) {
                    const float* src = v.plane(c);
                    for (size_t k = 0; k < n; ++k) r.image.pixel(s.px[k], s.py[k])[c] = src[k];
                }
            }
        }
        const size_t finished = ++done;
        if (options.progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            options.progress(finished, tile_count);
        }
    };

    const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, tile_count, 1), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t t = r.begin(); t != r.end(); ++t) bake_tile(t);
        });
    });
    return result;
}

}  // namespace texgraph
