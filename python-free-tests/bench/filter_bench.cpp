// Benchmarks of the filter family's raster operations (issue 20): the operation alone over a
// 4096^2 one-channel buffer (a perlin noise baked once), on 1 and 2 threads (the argument).
// Items per second are texels per second. The blur's cost does not depend on its radius
// (three box passes per axis with running sums): r4, r32 and r128 are radii (standard
// deviations) of 4, 32 and 128 texels.

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "bench_util.hpp"
#include "graph/stage.hpp"
#include "parallel/parallel.hpp"

namespace texgraph {
namespace {

constexpr int kSize = 4096;

/// Times the raster operation of `graph`'s one raster node (its input "src") over the grid.
void time_filter(benchmark::State& state, const std::string& node_fields) {
    const auto p = bench::compile_or_die(
        R"({"texgraph": 1, "nodes": {"src": {"type": "perlin", "frequency": 8}, "f": {"input": "src", )" +
        node_fields + R"(}}, "outputs": {"out": "f"}})");
    const StagePlan& plan = *p->stage_plan();
    const RasterNode& op = *plan.stages.at(0).impl;
    const StageGrid grid = image_grid(*p, kSize, kSize);
    const TexelBox whole = TexelBox::whole(grid);
    // The input: the noise baked once (bake_2d of its own graph).
    const auto src = bench::compile_or_die(
        R"({"texgraph": 1, "nodes": {"src": {"type": "perlin", "frequency": 8}}, "outputs": {"out": "src"}})");
    BakeOptions o;
    o.width = o.height = kSize;
    const auto images = bake_2d(*src, o);
    StageBuffer in(grid, whole, 1);
    std::copy_n(images[0].image.data(), in.count(), in.plane(0));
    StageBuffer out(grid, whole, 1);
    parallel::Arena arena(static_cast<int>(state.range(0)));
    arena.execute([&] { op.run({&in}, out); });  // once untimed: threads started, pages touched
    for (auto _ : state) {
        arena.execute([&] { op.run({&in}, out); });
        benchmark::DoNotOptimize(out.plane(0));
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(in.count()));
}

std::string blur(int texels) {
    return R"("type": "blur", "radius": )" + std::to_string(static_cast<double>(texels) / kSize);
}

void BM_Filter_Blur_4096_r4(benchmark::State& state) { time_filter(state, blur(4)); }
void BM_Filter_Blur_4096_r32(benchmark::State& state) { time_filter(state, blur(32)); }
void BM_Filter_Blur_4096_r128(benchmark::State& state) { time_filter(state, blur(128)); }
void BM_Filter_DistanceTransform_4096(benchmark::State& state) {
    time_filter(state, R"("type": "distance_transform", "threshold": 0.4)");
}

BENCHMARK(BM_Filter_Blur_4096_r4)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Filter_Blur_4096_r32)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Filter_Blur_4096_r128)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Filter_DistanceTransform_4096)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// slope_blur over 2048^2: its input a perlin noise of frequency 8, its slope one of frequency
// 4, both baked once; 8 samples, a path 0.03 uv long (61 texels). Items per second are texels
// per second.
void BM_Filter_SlopeBlur_2048(benchmark::State& state) {
    constexpr int kSide = 2048;
    const std::string nodes =
        R"("n": {"type": "perlin", "frequency": 8}, "s": {"type": "perlin", "frequency": 4, "seed": 5})";
    const auto p = bench::compile_or_die(R"({"texgraph": 1, "nodes": {)" + nodes +
                                         R"(, "f": {"type": "slope_blur", "input": "n", "slope": "s", )"
                                         R"("intensity": 0.03, "samples": 8}}, "outputs": {"out": "f"}})");
    const RasterNode& op = *p->stage_plan()->stages.at(0).impl;
    const StageGrid grid = image_grid(*p, kSide, kSide);
    const TexelBox whole = TexelBox::whole(grid);
    std::vector<StageBuffer> in;
    for (const char* id : {"n", "s"}) {
        const auto src = bench::compile_or_die(R"({"texgraph": 1, "nodes": {)" + nodes +
                                               R"(}, "outputs": {"out": ")" + id + R"("}})");
        BakeOptions o;
        o.width = o.height = kSide;
        const auto images = bake_2d(*src, o);
        in.emplace_back(grid, whole, 1);
        std::copy_n(images[0].image.data(), in.back().count(), in.back().plane(0));
    }
    StageBuffer out(grid, whole, 1);
    parallel::Arena arena(static_cast<int>(state.range(0)));
    arena.execute([&] { op.run({&in[0], &in[1]}, out); });  // once untimed
    for (auto _ : state) {
        arena.execute([&] { op.run({&in[0], &in[1]}, out); });
        benchmark::DoNotOptimize(out.plane(0));
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(out.count()));
}
BENCHMARK(BM_Filter_SlopeBlur_2048)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace texgraph

// Issue 20, part B: flood_fill (the regions of the noise above 0.1, a random value each).
namespace texgraph {
namespace {

void BM_Filter_FloodFill_4096(benchmark::State& state) {
    time_filter(state, R"("type": "flood_fill", "threshold": 0.1)");
}
BENCHMARK(BM_Filter_FloodFill_4096)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace texgraph
