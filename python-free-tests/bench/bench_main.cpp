// texgraph benchmarks. Names are stable so scripts can read them:
//   BM_Kernel_*: the noise kernel alone on the grid;
//   BM_Graph_*:  a graph file through the compiler, evaluator and bake, one thread;
//   BM_Bake_*:   whole sample bakes on every core;
//   BM_Volume_*: 3D bakes with their export (VDB), slab by slab as `texgraph bake` does;
//   BM_libnoise_*: libnoise (a peer) on the same grid, when CMake found it;
//   BM_FastNoise2_*: FastNoise2 (a peer) on the same grids, when configured with
//                -DTEXGRAPH_FASTNOISE2_DIR (fastnoise2_bench.cpp);
//   BM_Mip_*:    the levels of a mip pyramid from a 4096^2 float RGBA base (no file I/O);
//                bytes per second count the base level read once.
// Grids: 1024^2 samples for 2D, 128^3 for 3D, frequency 0.02 per sample, lacunarity 2,
// gain 0.5. Items per second are samples per second. TEXGRAPH_SIMD_TARGET=AVX2 (any name
// of noise::simd_targets_available()) forces the kernels' instruction set.

#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bake/bake.hpp"
#include "bench_util.hpp"
#include "mip/mip_pyramid.hpp"
#include "nodes/nodes.hpp"
#include "noise/perlin.hpp"
#include "volume/vdb.hpp"

#ifdef TEXGRAPH_HAVE_LIBNOISE
#include <noise.h>
#endif

namespace texgraph {
namespace {

constexpr int k2D = 1024;
constexpr int k3D = 128;
constexpr float kFreq = 0.02f;

using bench::compile_or_die;

std::string perlin_graph(double freq, bool tileable, int octaves) {
    std::string nodes = R"("n": {"type": "perlin", "frequency": )" + std::to_string(freq) + "}";
    std::string out = "n";
    if (octaves > 0) {
        nodes += R"(, "f": {"type": "fbm", "input": "n", "octaves": )" + std::to_string(octaves) + "}";
        out = "f";
    }
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {)" + nodes + R"(}, "outputs": {"out": ")" + out + R"("}})";
}

void BM_Kernel_Perlin2D(benchmark::State& state) {
    noise::PerlinParams prm;
    const noise::PerlinLattice lat(0, prm);
    // The kernel writes the whole grid, as the graph's bake does.
    std::vector<float> x(k2D), y(k2D), out(size_t{k2D} * k2D);
    for (int i = 0; i < k2D; ++i) x[i] = i * kFreq;
    for (auto _ : state) {
        for (int j = 0; j < k2D; ++j) {
            std::fill(y.begin(), y.end(), j * kFreq);
            noise::perlin_block_planar(lat, x.data(), y.data(), 0.0f, k2D, out.data() + size_t{k2D} * j);
        }
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * k2D * k2D);
    state.SetLabel(noise::simd_target_active());
}

void BM_Kernel_Perlin3D(benchmark::State& state) {
    noise::PerlinParams prm;
    const noise::PerlinLattice lat(0, prm);
    std::vector<float> x(k3D), y(k3D), z(k3D), out(size_t{k3D} * k3D * k3D);
    for (int i = 0; i < k3D; ++i) x[i] = i * kFreq;
    for (auto _ : state) {
        for (int k = 0; k < k3D; ++k)
            for (int j = 0; j < k3D; ++j) {
                std::fill(y.begin(), y.end(), j * kFreq);
                std::fill(z.begin(), z.end(), k * kFreq);
                noise::perlin_block(lat, x.data(), y.data(), z.data(), k3D,
                                    out.data() + (size_t{k3D} * k + j) * k3D);
            }
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * k3D * k3D * k3D);
    state.SetLabel(noise::simd_target_active());
}

// The kernels' per-lane path: the points of the 2D / 3D grid above (a 1024-point row of
// each) in a scrambled order, so that no vector of samples is part of a row.
void kernel_scattered(benchmark::State& state, bool planar) {
    noise::PerlinParams prm;
    const noise::PerlinLattice lat(0, prm);
    const size_t n = 1 << 16;
    std::vector<float> x(n), y(n), z(n), out(n);
    for (size_t i = 0; i < n; ++i) {
        const size_t k = (i * 40503u) % n;  // odd multiplier: a permutation of 0..n-1
        x[i] = static_cast<float>(k % 1024) * kFreq;
        y[i] = static_cast<float>(k / 1024) * kFreq;
        z[i] = static_cast<float>((k * 7) % 128) * kFreq;
    }
    for (auto _ : state) {
        if (planar)
            noise::perlin_block_planar(lat, x.data(), y.data(), 0.0f, n, out.data());
        else
            noise::perlin_block(lat, x.data(), y.data(), z.data(), n, out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
    state.SetLabel(noise::simd_target_active());
}
void BM_Kernel_Perlin2D_Scattered(benchmark::State& state) { kernel_scattered(state, true); }
void BM_Kernel_Perlin3D_Scattered(benchmark::State& state) { kernel_scattered(state, false); }

// A graph over the 1024^2 grid through bake_2d on one thread. In uv units the frequency
// 0.02 per sample is 20.48; tileable graphs use 20 (an integer period).
void graph_2d(benchmark::State& state, bool tileable, int octaves) {
    bench::time_bake_2d(state,
                        *compile_or_die(perlin_graph(tileable ? 20.0 : kFreq * k2D, tileable, octaves)), k2D);
}

// A graph over the 128^3 grid of voxel centres through bake_3d on one thread.
void graph_3d(benchmark::State& state, bool tileable, int octaves) {
    const double f = tileable ? 3.0 : kFreq * k3D;  // 2.56 cells across the box
    bench::time_bake_3d(state, *compile_or_die(perlin_graph(f, tileable, octaves)), k3D);
}

void BM_Graph_Perlin2D(benchmark::State& s) { graph_2d(s, false, 0); }
void BM_Graph_Perlin2D_Tileable(benchmark::State& s) { graph_2d(s, true, 0); }
void BM_Graph_Fbm2D_6(benchmark::State& s) { graph_2d(s, false, 6); }
void BM_Graph_Fbm2D_6_Tileable(benchmark::State& s) { graph_2d(s, true, 6); }
void BM_Graph_Perlin3D(benchmark::State& s) { graph_3d(s, false, 0); }
void BM_Graph_Perlin3D_Tileable(benchmark::State& s) { graph_3d(s, true, 0); }
void BM_Graph_Fbm3D_6(benchmark::State& s) { graph_3d(s, false, 6); }
void BM_Graph_Fbm3D_6_Tileable(benchmark::State& s) { graph_3d(s, true, 6); }

BENCHMARK(BM_Kernel_Perlin2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kernel_Perlin3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kernel_Perlin2D_Scattered)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kernel_Perlin3D_Scattered)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Perlin2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Perlin2D_Tileable)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Perlin3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Perlin3D_Tileable)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Fbm2D_6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Fbm2D_6_Tileable)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Fbm3D_6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Fbm3D_6_Tileable)->Unit(benchmark::kMillisecond);

// Thread scaling: a 2048^2 bake of 6-octave fBm into a reused image, 1 and 2 threads
// (arguments: threads, tile size).
void BM_Bake_Fbm2D_6_2048(benchmark::State& state) {
    const auto p = compile_or_die(perlin_graph(20.0, true, 6));
    BakeOptions o;
    o.width = o.height = 2048;
    o.threads = static_cast<int>(state.range(0));
    o.tile_size = static_cast<int>(state.range(1));
    std::vector<BakedImage> images;
    bake_2d(*p, o, images);
    for (auto _ : state) {
        bake_2d(*p, o, images);
        benchmark::DoNotOptimize(images[0].image.data());
    }
    state.SetItemsProcessed(state.iterations() * 2048 * 2048);
}
BENCHMARK(BM_Bake_Fbm2D_6_2048)->Args({1, 64})->Args({2, 64})->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole sample bakes (2048^2, every core unless --threads is given by the range), each
// into new images as `texgraph bake` does.
void BM_Bake_Sample(benchmark::State& state, const char* sample) {
    std::ifstream in(std::string(TEXGRAPH_SOURCE_DIR) + "/samples/" + sample);
    std::stringstream text;
    text << in.rdbuf();
    const auto p = compile_or_die(text.str());
    BakeOptions o;
    o.width = o.height = 2048;
    o.threads = static_cast<int>(state.range(0));
    for (auto _ : state) {
        auto images = bake_2d(*p, o);
        benchmark::DoNotOptimize(images[0].image.data());
    }
    state.SetItemsProcessed(state.iterations() * 2048 * 2048);
}
BENCHMARK_CAPTURE(BM_Bake_Sample, marble, "marble.json")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Bake_Sample, clouds, "clouds.json")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// samples/cloud_volume.json baked at N^3 over the unit box on every core, in slabs of about
// 64 MiB (as `texgraph bake` does), each slab inserted into a sparse FloatGrid, then written
// with Blosc to a temporary .vdb: bake + export, as `texgraph bake --size NxNxN -o x.vdb`.
void BM_Volume_CloudToVdb(benchmark::State& state) {
    std::ifstream in(std::string(TEXGRAPH_SOURCE_DIR) + "/samples/cloud_volume.json");
    std::stringstream text;
    text << in.rdbuf();
    const auto p = compile_or_die(text.str());
    const int n = static_cast<int>(state.range(0));
    const int slab =
        std::min(n, std::max(8, static_cast<int>((size_t{64} << 20) / (size_t{4} * n * n)) / 8 * 8));
    const std::string path =
        (std::filesystem::temp_directory_path() / ("texgraph-bench-" + std::to_string(::getpid()) + ".vdb"))
            .string();
    uint64_t active = 0;
    for (auto _ : state) {
        VdbWriteOptions w;
        w.width = w.height = w.depth = n;
        VdbWriter writer({{"density", 1}}, w);
        VolumeBakeOptions o;
        o.width = o.height = o.depth = n;
        std::vector<BakedVolume> volumes;
        for (int z0 = 0; z0 < n; z0 += slab) {
            o.z_begin = z0;
            o.z_end = std::min(n, z0 + slab);
            bake_3d(*p, o, volumes);
            writer.add_slab(0, volumes[0].volume, z0);
        }
        std::string error;
        if (!writer.write(path, path, error)) {
            state.SkipWithError(error.c_str());
            break;
        }
        active = writer.stats()[0].active_voxels;
    }
    std::filesystem::remove(path);
    state.SetItemsProcessed(state.iterations() * n * n * n);
    state.counters["active_voxels"] = static_cast<double>(active);
}
BENCHMARK(BM_Volume_CloudToVdb)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Volume_CloudToVdb)->Arg(512)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef TEXGRAPH_HAVE_LIBNOISE
void libnoise_3d(benchmark::State& state, int octaves) {
    ::noise::module::Perlin m;
    m.SetOctaveCount(octaves);
    m.SetFrequency(1.0);
    m.SetLacunarity(2.0);
    m.SetPersistence(0.5);
    m.SetNoiseQuality(::noise::QUALITY_STD);
    double sink = 0;
    for (auto _ : state) {
        for (int k = 0; k < k3D; ++k)
            for (int j = 0; j < k3D; ++j)
                for (int i = 0; i < k3D; ++i) sink += m.GetValue(i * kFreq, j * kFreq, k * kFreq);
    }
    benchmark::DoNotOptimize(sink);
    state.SetItemsProcessed(state.iterations() * k3D * k3D * k3D);
}
void BM_libnoise_Perlin3D(benchmark::State& s) { libnoise_3d(s, 1); }
void BM_libnoise_Fbm3D_6(benchmark::State& s) { libnoise_3d(s, 6); }
BENCHMARK(BM_libnoise_Perlin3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_libnoise_Fbm3D_6)->Unit(benchmark::kMillisecond);
#endif

}  // namespace
}  // namespace texgraph

namespace texgraph {
namespace {

/// levels 1.. of a 4096^2 RGBA float pyramid: args (filter, threads).
void BM_Mip_4096_RGBA(benchmark::State& state) {
    constexpr int kSide = 4096;
    MipPyramid p(kSide, kSide, 1, 4);
    float* base = p.data(0);
    for (size_t i = 0; i < p.level(0).size; ++i)
        base[i] = static_cast<float>((i * 2654435761u) % 1000) * 1e-3f;
    MipOptions o;
    o.filter = static_cast<MipFilter>(state.range(0));
    o.threads = static_cast<int>(state.range(1));
    o.wrap = WrapMode::Repeat;
    fill_mip_levels(p, o);  // touches every page once, outside the timing
    for (auto _ : state) {
        fill_mip_levels(p, o);
        benchmark::DoNotOptimize(p.data(1));
    }
    state.SetLabel(mip_filter_name(o.filter));
    state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(p.level(0).size * sizeof(float)));
}
BENCHMARK(BM_Mip_4096_RGBA)
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->ArgNames({"filter", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace texgraph

// BENCHMARK_MAIN(), after TEXGRAPH_SIMD_TARGET (bench_util.hpp) has picked the kernels'
// instruction set.
int main(int argc, char** argv) {
    if (!texgraph::bench::force_simd_target_from_env()) return 2;
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
