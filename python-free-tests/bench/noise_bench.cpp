// Benchmarks of the hash-based noise nodes, through the graph as BM_Graph_Perlin* in
// bench_main.cpp (same grids: 1024^2 samples for 2D, 128^3 for 3D, frequency 0.02 per
// sample, one thread, non-tileable). Items per second are samples per second.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "noise/perlin.hpp"

namespace texgraph {
namespace {

constexpr int k2D = 1024;
constexpr int k3D = 128;
constexpr double kFreq = 0.02;

std::unique_ptr<Program> compile_graph(const std::string& node_json) {
    const std::string text = R"({"texgraph": 1, "tileable": false, "nodes": {"n": )" + node_json +
                             R"(}, "outputs": {"out": "n"}})";
    Diagnostics d("noise_bench.json");
    auto p = compile_text(text, "noise_bench.json", builtin_nodes(), d);
    if (!p) {
        std::fprintf(stderr, "%s", d.format().c_str());
        std::abort();
    }
    return p;
}

/// A node of `type` with `extra` fields at `freq` cells per unit.
std::string node(const char* type, double freq, const char* extra = "") {
    return std::string(R"({"type": ")") + type + R"(", "frequency": )" + std::to_string(freq) + extra + "}";
}

void graph_2d(benchmark::State& state, const std::string& node_json) {
    const auto p = compile_graph(node_json);
    BakeOptions o;
    o.width = o.height = k2D;
    o.threads = 1;
    std::vector<BakedImage> images;
    bake_2d(*p, o, images);  // allocate (and fault in) the image once
    for (auto _ : state) {
        bake_2d(*p, o, images);
        benchmark::DoNotOptimize(images[0].image.data());
    }
    state.SetItemsProcessed(state.iterations() * k2D * k2D);
    state.SetLabel(noise::simd_target_active());
}

void graph_3d(benchmark::State& state, const std::string& node_json) {
    const auto p = compile_graph(node_json);
    VolumeBakeOptions o;
    o.width = o.height = o.depth = k3D;
    o.threads = 1;
    std::vector<BakedVolume> volumes;
    bake_3d(*p, o, volumes);
    for (auto _ : state) {
        bake_3d(*p, o, volumes);
        benchmark::DoNotOptimize(volumes[0].volume.data());
    }
    state.SetItemsProcessed(state.iterations() * k3D * k3D * k3D);
    state.SetLabel(noise::simd_target_active());
}

void BM_Graph_Simplex2D(benchmark::State& s) { graph_2d(s, node("simplex", kFreq * k2D)); }
// The 2D form (dimensions "2d"): three triangle vertices instead of four tetrahedron ones.
void BM_Graph_Simplex2D_2d(benchmark::State& s) {
    graph_2d(s, node("simplex", kFreq * k2D, R"(, "dimensions": "2d")"));
}
void BM_Graph_Simplex3D(benchmark::State& s) { graph_3d(s, node("simplex", kFreq * k3D)); }
void BM_Graph_Cellular2D(benchmark::State& s) { graph_2d(s, node("cellular", kFreq * k2D)); }
void BM_Graph_Cellular2D_2d(benchmark::State& s) {
    graph_2d(s, node("cellular", kFreq * k2D, R"(, "dimensions": "2d")"));
}
void BM_Graph_Cellular3D(benchmark::State& s) { graph_3d(s, node("cellular", kFreq * k3D)); }
void BM_Graph_Cellular2D_F2(benchmark::State& s) {
    graph_2d(s, node("cellular", kFreq * k2D, R"(, "output": "f2_minus_f1")"));
}
void BM_Graph_Value2D(benchmark::State& s) { graph_2d(s, node("value", kFreq * k2D)); }
void BM_Graph_Value3D(benchmark::State& s) { graph_3d(s, node("value", kFreq * k3D)); }
// One value per texel, as the node's doc recommends.
void BM_Graph_WhiteNoise2D(benchmark::State& s) { graph_2d(s, node("white_noise", k2D)); }

BENCHMARK(BM_Graph_Simplex2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Simplex2D_2d)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Simplex3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Cellular2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Cellular2D_2d)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Cellular3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Cellular2D_F2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Value2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Value3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_WhiteNoise2D)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace texgraph
