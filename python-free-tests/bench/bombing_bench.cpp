// Benchmarks of the bombing family (issue 4): the bomb node over the 1024^2 grid through
// bake_2d on one thread, as the BM_Graph_* benchmarks in bench_main.cpp. Items per second
// are samples per second.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bake/bake.hpp"
#include "bench_util.hpp"
#include "nodes/nodes.hpp"

namespace texgraph {
namespace {

constexpr int kSize = 1024;

void bake_bomb(benchmark::State& state, const std::string& graph) {
    bench::time_bake_2d(state, *bench::compile_or_die(graph), kSize);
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
