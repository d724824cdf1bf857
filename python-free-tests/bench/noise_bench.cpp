// Benchmarks of the hash-based noise nodes, through the graph as BM_Graph_Perlin* in
// bench_main.cpp (same grids: 1024^2 samples for 2D, 128^3 for 3D, frequency 0.02 per
// sample, one thread, non-tileable). Items per second are samples per second.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bake/bake.hpp"
#include "bench_util.hpp"
#include "nodes/nodes.hpp"
#include "noise/perlin.hpp"

namespace texgraph {
namespace {

constexpr int k2D = 1024;
constexpr int k3D = 128;
constexpr double kFreq = 0.02;

std::unique_ptr<Program> compile_graph(const std::string& node_json) {
    return bench::compile_or_die(R"({"texgraph": 1, "tileable": false, "nodes": {"n": )" + node_json +
                                 R"(}, "outputs": {"out": "n"}})");
}

/// A node of `type` with `extra` fields at `freq` cells per unit.
std::string node(const char* type, double freq, const char* extra = "") {
    return std::string(R"({"type": ")") + type + R"(", "frequency": )" + std::to_string(freq) + extra + "}";
}

void graph_2d(benchmark::State& state, const std::string& node_json) {
    bench::time_bake_2d(state, *compile_graph(node_json), k2D);
}

void graph_3d(benchmark::State& state, const std::string& node_json) {
    bench::time_bake_3d(state, *compile_graph(node_json), k3D);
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
// A non-tileable graph whose output is the domain_warp `n` of the perlin node `p`.
std::unique_ptr<Program> compile_warp_graph(const std::string& warp_json, const std::string& perlin_json) {
    return bench::compile_or_die(R"({"texgraph": 1, "tileable": false, "nodes": {"p": )" + perlin_json +
                                 R"(, "n": )" + warp_json + R"(}, "outputs": {"out": "n"}})");
}

/// One warp octave at the perlin input's frequency of `cells` per unit, moving points by up
/// to about one lattice cell (strength 1 / cells: Perlin's displacement is within [-1, 1]),
/// the peer of BM_FastNoise2_DomainWarp* (DomainWarpGradient over Perlin, amplitude 1 cell).
std::unique_ptr<Program> warp_graph(double cells) {
    const std::string warp = R"({"type": "domain_warp", "input": "p", "octaves": 1, "frequency": )" +
                             std::to_string(cells) + R"(, "strength": )" + std::to_string(1.0 / cells) + "}";
    return compile_warp_graph(warp, node("perlin", cells));
}

void BM_Graph_DomainWarp2D(benchmark::State& s) { bench::time_bake_2d(s, *warp_graph(kFreq * k2D), k2D); }
void BM_Graph_DomainWarp3D(benchmark::State& s) { bench::time_bake_3d(s, *warp_graph(kFreq * k3D), k3D); }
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
BENCHMARK(BM_Graph_DomainWarp2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_DomainWarp3D)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace texgraph
