// Benchmarks of the bombing family (issue 4): the bomb node over the 1024^2 grid through
// bake_2d on one thread, as the BM_Graph_* benchmarks in bench_main.cpp. Items per second
// are samples per second.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"

namespace texgraph {
namespace {

constexpr int kSize = 1024;

std::unique_ptr<Program> compile_bomb(const std::string& text) {
    Diagnostics d("bombing_bench.json");
    auto p = compile_text(text, "bombing_bench.json", builtin_nodes(), d);
    if (!p) {
        std::fprintf(stderr, "%s", d.format().c_str());
        std::abort();
    }
    return p;
}

void bake_bomb(benchmark::State& state, const std::string& graph) {
    const auto p = compile_bomb(graph);
    BakeOptions o;
    o.width = o.height = kSize;
    o.threads = 1;
    std::vector<BakedImage> images;
    bake_2d(*p, o, images);  // allocate (and fault in) the image once
    for (auto _ : state) {
        bake_2d(*p, o, images);
        benchmark::DoNotOptimize(images[0].image.data());
    }
    state.SetItemsProcessed(state.iterations() * kSize * kSize);
}

/// 16 cells per unit, `instances` rotated soft discs per cell, 0.5 to 1 cell wide, topmost.
std::string bomb_graph(int instances, const std::string& stamp) {
    std::string nodes;
    std::string fields = R"("type": "bomb", "cells": 16, "instances": )" + std::to_string(instances);
    if (!stamp.empty()) {
        nodes = R"("stamp": )" + stamp + ", ";
        fields += R"(, "stamp": "stamp", "stamp_offset": true)";
    }
    return R"({"texgraph": 1, "nodes": {)" + nodes + R"("b": {)" + fields + R"(}}, "outputs": {"out": "b"}})";
}

void BM_Graph_Bomb2D(benchmark::State& state) {
    bake_bomb(state, bomb_graph(static_cast<int>(state.range(0)), ""));
}

// A perlin stamp (4 cells across each bomb), evaluated only where bombs cover.
void BM_Graph_Bomb2D_Stamp(benchmark::State& state) {
    bake_bomb(state, bomb_graph(static_cast<int>(state.range(0)), R"({"type": "perlin", "frequency": 4})"));
}

BENCHMARK(BM_Graph_Bomb2D)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Graph_Bomb2D_Stamp)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace texgraph
