#include "bake/bake.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "graph/stage.hpp"
#include "noise/simd.hpp"
#include "parallel/parallel.hpp"

namespace texgraph {

namespace {
/// Writes points [first, first + n) of v's planes into interleaved pixels:
/// dst[i * nc + c] = plane c [first + i].
void interleave(const Value& v, size_t first, int nc, size_t n, float* dst) {
    if (nc == 1) {
        std::copy_n(v.plane(0) + first, n, dst);
        return;
    }
    if (nc == 3) {
        const float *r = v.plane(0) + first, *g = v.plane(1) + first, *b = v.plane(2) + first;
        for (size_t i = 0; i < n; ++i) {
            dst[3 * i] = r[i];
            dst[3 * i + 1] = g[i];
            dst[3 * i + 2] = b[i];
        }
        return;
    }
    for (int c = 0; c < nc; ++c)
        for (size_t i = 0; i < n; ++i) dst[i * nc + c] = v.plane(c)[first + i];
}
/// The program outputs named in `names` (all of them when empty), in program order.
/// Throws std::invalid_argument for a name the program does not have.
std::vector<const ProgramOutput*> wanted_outputs(const Program& program,
                                                 const std::vector<std::string>& names) {
    for (const auto& name : names)
        if (!program.output(name)) throw std::invalid_argument("the graph has no output '" + name + "'");
    std::vector<const ProgramOutput*> wanted;
    for (const auto& o : program.outputs())
        if (names.empty() || std::find(names.begin(), names.end(), o.name) != names.end())
            wanted.push_back(&o);
    return wanted;
}

/// The evaluation block length: the requested one within [granule, kMaxBlock], rounded
/// down to the SIMD granule so kernels never run a scalar tail.
size_t block_length(size_t requested) {
    const size_t granule = noise::kBlockGranule;
    const size_t block = std::clamp<size_t>(requested, granule, kMaxBlock);
    return block - block % granule;
}

/// What each worker thread of a bake owns: its evaluation context and coordinate arrays.
struct BakeThread {
    explicit BakeThread(const Program& p) : ctx(p) {}
    EvalContext ctx;
    alignas(64) float x[kMaxBlock];
    alignas(64) float y[kMaxBlock];
    alignas(64) float z[kMaxBlock];
    float z_filled = std::numeric_limits<float>::quiet_NaN();  // the value z[] holds
    // What x[] holds: the columns of a block that started at column x_column and held x_n
    // points of rows of x_width columns (x_n == 0: nothing known).
    size_t x_column = 0, x_width = 0, x_n = 0;

    /// Fills x and y with points [first, first + n) of consecutive rows of `width` points:
    /// x from cols (the coordinate of each column), y from row_y(row). x is left as it is
    /// when the previous block had the same layout.
    template <class RowY>
    void fill_rows(const float* cols, size_t width, size_t first, size_t n, RowY row_y) {
        const bool same_x = x_n == n && x_width == width && x_column == first % width;
        for (size_t p = 0; p < n;) {
            const size_t idx = first + p, row = idx / width, col = idx % width;
            const size_t len = std::min(width - col, n - p);
            if (!same_x) std::copy_n(cols + col, len, x + p);
            std::fill_n(y + p, len, row_y(row));
            p += len;
        }
        x_column = first % width;
        x_width = width;
        x_n = n;
    }

    /// The block of the first n points of x and y, all at z = z_value, padded to the SIMD
    /// granule by repeating the last point (padded results are dropped).
    Block planar_block(size_t n, float z_value) {
        const size_t padded = noise::pad_to_granule(n);
        for (size_t k = n; k < padded; ++k) {
            x[k] = x[n - 1];
            y[k] = y[n - 1];
        }
        if (!(z_filled == z_value)) {
            std::fill_n(z, kMaxBlock, z_value);
            z_filled = z_value;
        }
        Block b = ctx.block(x, y, z, padded);
        b.z_const = true;
        b.z_value = z_value;
        return b;
    }
};

}  // namespace

std::vector<StageNeed> plan_bake_stages(const Program& program, const BakeOptions& options) {
    if (!program.stage_plan()) return {};
    const int W = options.width, H = options.height;
    const int rx1 = options.region[2] < 0 ? W : options.region[2],
              ry1 = options.region[3] < 0 ? H : options.region[3];
    std::vector<InputRef> sources;
    for (const auto* o : wanted_outputs(program, options.outputs)) sources.push_back(o->source);
    const float spacing = options.band_limit ? 1.0f / static_cast<float>(std::min(W, H)) : 0.0f;
    const TexelBox box{{options.region[0], options.region[1], 0}, {rx1, ry1, 1}};
    return plan_stages(program, image_grid(program, W, H, spacing), box, sources);
}

std::vector<StageNeed> plan_bake_stages(const Program& program, const VolumeBakeOptions& options) {
    if (!program.stage_plan()) return {};
    std::vector<InputRef> sources;
    for (const auto* o : wanted_outputs(program, options.outputs)) sources.push_back(o->source);
    const TexelBox box{{0, 0, options.z_begin},
                       {options.width, options.height, options.z_end < 0 ? options.depth : options.z_end}};
    return plan_stages(program,
                       volume_grid(program, options.width, options.height, options.depth, options.bounds),
                       box, sources);
}

std::vector<BakedImage> bake_2d(const Program& program, const BakeOptions& options) {
    std::vector<BakedImage> result;
    bake_2d(program, options, result);
    return result;
}

void bake_2d(const Program& program, const BakeOptions& options, std::vector<BakedImage>& result) {
    const int W = options.width, H = options.height;
    if (W <= 0 || H <= 0) throw std::invalid_argument("bake size must be positive");
    if (static_cast<double>(W) * H * 3 > 1e12) throw std::invalid_argument("bake size is too large");
    const int rx0 = options.region[0], ry0 = options.region[1];
    const int rx1 = options.region[2] < 0 ? W : options.region[2],
              ry1 = options.region[3] < 0 ? H : options.region[3];
    if (rx0 < 0 || ry0 < 0 || rx1 > W || ry1 > H || rx0 >= rx1 || ry0 >= ry1)
        throw std::invalid_argument("bake region must be a non-empty rectangle within the image");
    const int RW = rx1 - rx0, RH = ry1 - ry0;
    const int tile = std::clamp(options.tile_size, 1, std::max(RW, RH));
    const size_t block = block_length(options.block_size);
    const std::vector<const ProgramOutput*> wanted = wanted_outputs(program, options.outputs);
    bool reusable = result.size() == wanted.size();
    for (size_t k = 0; reusable && k < wanted.size(); ++k)
        reusable = result[k].output == wanted[k] && result[k].image.width() == RW &&
                   result[k].image.height() == RH &&
                   result[k].image.channels() == channel_count(wanted[k]->type);
    if (!reusable) {
        result.clear();
        for (const auto* o : wanted)
            result.push_back({o, Image::uninitialized(RW, RH, channel_count(o->type))});
    }

    // The units of parallel work are strips of whole rows of the region holding about
    // tile * tile pixels, so that blocks are runs of consecutive pixels: long rows for the
    // noise kernels' row path, and one contiguous range of each image. Pixel coordinates
    // are those of the whole grid.
    const int strip_rows = static_cast<int>(std::clamp<int64_t>(int64_t{tile} * tile / RW, 1, RH));
    const size_t strip_count = static_cast<size_t>((RH + strip_rows - 1) / strip_rows);
    const float texel = 1.0f / static_cast<float>(std::min(W, H));
    const float spacing = options.band_limit ? texel : 0.0f;
    const int threads = options.threads > 0 ? options.threads : parallel::max_concurrency();
    // Raster stages first, over the region grown by what reads them (graph/stage.hpp).
    StageSet stages;
    if (program.stage_plan()) stages = prepare_stages(program, plan_bake_stages(program, options), threads);
    std::vector<float> u(static_cast<size_t>(RW));  // u of each column of the region
    for (int i = 0; i < RW; ++i)
        u[static_cast<size_t>(i)] = (static_cast<float>(rx0 + i) + 0.5f) / static_cast<float>(W);
    std::atomic<size_t> done{0};
    std::mutex progress_mutex;

    parallel::ThreadLocal<std::unique_ptr<BakeThread>> states([&] {
        auto s = std::make_unique<BakeThread>(program);
        s->ctx.set_stages(&stages);
        return s;
    });

    auto bake_strip = [&](size_t t) {
        BakeThread& s = *states.local();
        const int y0 = static_cast<int>(t) * strip_rows, y1 = std::min(RH, y0 + strip_rows);
        const size_t points = static_cast<size_t>(y1 - y0) * RW;
        for (size_t first = 0; first < points; first += block) {
            const size_t n = std::min(block, points - first);
            s.fill_rows(u.data(), static_cast<size_t>(RW), first, n, [&](size_t row) {
                return (static_cast<float>(ry0 + y0 + static_cast<int>(row)) + 0.5f) / static_cast<float>(H);
            });
            Block b = s.planar_block(n, 0.0f);
            b.spacing = spacing;
            b.texel = texel;
            for (auto& r : result) {
                const int nc = r.image.channels();
                float* dst = r.image.pixel(0, y0) + first * static_cast<size_t>(nc);
                // A block without padding is written straight into the image.
                if (nc == 1 && b.n == n && s.ctx.eval_into(r.output->source, b, dst)) continue;
                interleave(s.ctx.input(r.output->source, b), 0, nc, n, dst);
            }
        }
        if (options.progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);  // counts arrive in order
            options.progress(++done, strip_count);
        }
    };

    parallel::Arena arena(threads);
    arena.execute([&] {
        parallel::parallel_for_ranges(size_t{0}, strip_count, 1, [&](size_t b, size_t e) {
            for (size_t t = b; t != e; ++t) bake_strip(t);
        });
    });
}

void bake_3d(const Program& program, const VolumeBakeOptions& options, std::vector<BakedVolume>& result) {
    const int W = options.width, H = options.height, D = options.depth;
    if (W <= 0 || H <= 0 || D <= 0) throw std::invalid_argument("volume size must be positive");
    if (static_cast<double>(W) * H * D * 3 > 1e12) throw std::invalid_argument("volume size is too large");
    const int z_begin = options.z_begin, z_end = options.z_end < 0 ? D : options.z_end;
    if (z_begin < 0 || z_end > D || z_begin >= z_end)
        throw std::invalid_argument("volume slab must be a non-empty range of slices within the depth");
    const int slices = z_end - z_begin;
    const size_t block = block_length(options.block_size);
    const std::vector<const ProgramOutput*> wanted = wanted_outputs(program, options.outputs);
    bool reusable = result.size() == wanted.size();
    for (size_t k = 0; reusable && k < wanted.size(); ++k) {
        const Volume& v = result[k].volume;
        reusable = result[k].output == wanted[k] && v.width() == W && v.height() == H &&
                   v.depth() == slices && v.channels() == channel_count(wanted[k]->type);
    }
    if (!reusable) {
        result.clear();
        for (const auto* o : wanted) result.push_back({o, Volume(W, H, slices, channel_count(o->type))});
    }

    // Voxel centre -> bounds, per axis: lo + (i + 0.5) / n * (hi - lo).
    const auto& bd = options.bounds;
    auto centre = [](int i, int n, double lo, double hi) {
        return static_cast<float>(lo + (static_cast<double>(i) + 0.5) / n * (hi - lo));
    };
    std::vector<float> xs(static_cast<size_t>(W)), ys(static_cast<size_t>(H));
    for (int i = 0; i < W; ++i) xs[i] = centre(i, W, bd[0], bd[3]);
    for (int j = 0; j < H; ++j) ys[j] = centre(j, H, bd[1], bd[4]);
    const float texel = static_cast<float>(std::max((bd[3] - bd[0]) / W, (bd[4] - bd[1]) / H));
    const int threads = options.threads > 0 ? options.threads : parallel::max_concurrency();
    // Raster stages first, over the slab grown by what reads them (graph/stage.hpp).
    StageSet stages;
    if (program.stage_plan()) stages = prepare_stages(program, plan_bake_stages(program, options), threads);

    parallel::ThreadLocal<std::unique_ptr<BakeThread>> states([&] {
        auto s = std::make_unique<BakeThread>(program);
        s->ctx.set_stages(&stages);
        return s;
    });
    std::atomic<size_t> done{0};
    std::mutex progress_mutex;

    auto bake_slice = [&](int k) {  // k: the slice within the slab
        BakeThread& s = *states.local();
        const float zk = centre(z_begin + k, D, bd[2], bd[5]);
        const size_t points = static_cast<size_t>(W) * H;
        for (size_t first = 0; first < points; first += block) {
            const size_t n = std::min(block, points - first);
            // Runs along x: the block is whole or partial rows of the slice.
            s.fill_rows(xs.data(), static_cast<size_t>(W), first, n, [&](size_t row) { return ys[row]; });
            Block b = s.planar_block(n, zk);  // a slice: every point has z = zk
            b.texel = texel;
            for (auto& r : result) {
                const int nc = r.volume.channels();
                float* dst = r.volume.data() + (static_cast<size_t>(k) * points + first) * nc;
                if (nc == 1 && b.n == n && s.ctx.eval_into(r.output->source, b, dst)) continue;
                interleave(s.ctx.input(r.output->source, b), 0, nc, n, dst);
            }
        }
        if (options.progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            options.progress(++done, static_cast<size_t>(slices));
        }
    };

    parallel::Arena arena(threads);
    arena.execute([&] {
        parallel::parallel_for_ranges(0, slices, 1, [&](int b, int e) {
            for (int k = b; k != e; ++k) bake_slice(k);
        });
    });
}

std::vector<BakedPyramid> bake_2d_pyramids(const Program& program, const BakeOptions& options) {
    std::vector<BakedPyramid> result;
    std::vector<BakedImage> level;
    BakeOptions o = options;
    o.region = {0, 0, -1, -1};  // every level whole
    o.band_limit = true;
    o.progress = nullptr;
    const int levels = MipPyramid::level_count(options.width, options.height);
    for (int k = 0; k < levels; ++k) {
        o.width = std::max(1, options.width >> k);
        o.height = std::max(1, options.height >> k);
        bake_2d(program, o, level);
        if (k == 0)
            for (const auto& b : level)
                result.push_back({b.output, MipPyramid(o.width, o.height, 1, b.image.channels())});
        for (size_t i = 0; i < level.size(); ++i)
            std::copy_n(level[i].image.data(), level[i].image.size(), result[i].pyramid.data(k));
        if (options.progress) options.progress(static_cast<size_t>(k + 1), static_cast<size_t>(levels));
    }
    return result;
}

std::optional<NonFinite> find_non_finite(const Program& program, const std::vector<BakedImage>& images,
                                         const BakeOptions* options) {
    for (const BakedImage& b : images) {
        const Image& img = b.image;
        const float* p = img.data();
        size_t i = 0;
        while (i < img.size() && std::isfinite(p[i])) ++i;
        if (i == img.size()) continue;
        NonFinite f;
        f.output = b.output;
        const size_t texel = i / static_cast<size_t>(img.channels());
        // The pixel in the whole grid (the image may be a region of it).
        f.x = static_cast<int>(texel % static_cast<size_t>(img.width())) + (options ? options->region[0] : 0);
        f.y = static_cast<int>(texel / static_cast<size_t>(img.width())) + (options ? options->region[1] : 0);
        const int W = options ? options->width : img.width(), H = options ? options->height : img.height();
        f.nan = std::isnan(p[i]);
        // Evaluate every node at that pixel's centre, as the bake did (a planar block), with
        // the raster stages that pixel reads (the same bits as the bake's: graph/stage.hpp).
        EvalContext ctx(program);
        StageSet stages;
        if (program.stage_plan()) {
            const float spacing =
                options && options->band_limit ? 1.0f / static_cast<float>(std::min(W, H)) : 0.0f;
            const TexelBox box{{f.x, f.y, 0}, {f.x + 1, f.y + 1, 1}};
            stages = prepare_stages(
                program, plan_stages(program, image_grid(program, W, H, spacing), box, {b.output->source}),
                options ? options->threads : 0);
        }
        ctx.set_stages(&stages);
        const size_t n = noise::kBlockGranule;
        std::vector<float> xs(n, (static_cast<float>(f.x) + 0.5f) / static_cast<float>(W));
        std::vector<float> ys(n, (static_cast<float>(f.y) + 0.5f) / static_cast<float>(H));
        std::vector<float> zs(n, 0.0f);
        Block block = ctx.block(xs.data(), ys.data(), zs.data(), n);
        block.z_const = true;
        block.texel = 1.0f / static_cast<float>(std::min(W, H));  // as bake_2d
        // Only the nodes this output depends on (program order lists inputs first).
        std::vector<bool> feeds(program.nodes().size(), false);
        if (!b.output->source.is_constant()) feeds[static_cast<size_t>(b.output->source.node)] = true;
        for (int k = static_cast<int>(program.nodes().size()) - 1; k >= 0; --k)
            if (feeds[static_cast<size_t>(k)])
                for (int in : program.nodes()[static_cast<size_t>(k)].inputs)
                    feeds[static_cast<size_t>(in)] = true;
        for (int k = 0; k < static_cast<int>(program.nodes().size()) && f.node < 0; ++k) {
            if (!feeds[static_cast<size_t>(k)]) continue;
            const Value v = ctx.eval(k, block);
            for (int c = 0; c < v.channels(); ++c)
                if (!std::isfinite(v.plane(c)[0])) {
                    f.node = k;
                    f.nan = std::isnan(v.plane(c)[0]);
                    break;
                }
        }
        return f;
    }
    return std::nullopt;
}

}  // namespace texgraph
