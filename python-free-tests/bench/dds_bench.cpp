// Block compression of DDS files (BM_Bc1_4096, BM_Bc4_4096, BM_Bc5_4096, BM_Bc7_4096):
// encode_dds of one 4096^2 level of a smooth colour texture over 4-row strips on every core,
// libsquish's cluster fit for BC1-BC5 and texgraph's encoder (mip/bc7.hpp, default options)
// for BC7. Items per second are texels per second (megapixels: divide by 1e6).

#include <benchmark/benchmark.h>

#include <cmath>

#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {
namespace {

const MipPyramid& bench_level() {
    static const MipPyramid p = [] {
        MipPyramid m(4096, 4096, 1, 3, 1);
        float* d = m.data(0);
        for (int y = 0; y < 4096; ++y)
            for (int x = 0; x < 4096; ++x) {
                float* t = d + (static_cast<size_t>(y) * 4096 + x) * 3;
                t[0] = 0.5f + 0.5f * std::sin(x * 0.013f + std::sin(y * 0.021f) * 3.0f);
                t[1] = 0.5f + 0.5f * std::sin(y * 0.017f + std::cos(x * 0.011f) * 2.0f);
                t[2] = 0.5f + 0.25f * std::sin((x + y) * 0.05f);
            }
        return m;
    }();
    return p;
}

void run(benchmark::State& state, DdsFormat f) {
    const MipPyramid& p = bench_level();
    for (auto _ : state) benchmark::DoNotOptimize(encode_dds(p, f));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4096 * 4096);
}

void BM_Bc1_4096(benchmark::State& state) { run(state, DdsFormat::Bc1); }
void BM_Bc4_4096(benchmark::State& state) { run(state, DdsFormat::Bc4); }
void BM_Bc5_4096(benchmark::State& state) { run(state, DdsFormat::Bc5); }
void BM_Bc7_4096(benchmark::State& state) { run(state, DdsFormat::Bc7); }
void BM_Rgba8_4096(benchmark::State& state) { run(state, DdsFormat::Rgba8); }
BENCHMARK(BM_Bc1_4096)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Bc4_4096)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Bc5_4096)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Bc7_4096)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Rgba8_4096)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace texgraph
