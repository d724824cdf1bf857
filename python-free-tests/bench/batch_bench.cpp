// What texgraph batch saves by sharing graphs between jobs (issue 10): parsing a sample graph,
// compiling the parsed file (what a job with new parameter values pays), and a 64x64 bake of
// the compiled program (a small job's own work). One thread.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "bench_util.hpp"

namespace texgraph {
namespace {

std::string sample_text(const char* name) {
    std::ifstream in(std::string(TEXGRAPH_SOURCE_DIR) + "/samples/" + name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    if (!in || s.str().empty()) {
        std::fprintf(stderr, "cannot read samples/%s\n", name);
        std::abort();
    }
    return s.str();
}

void BM_Batch_ParseGraph(benchmark::State& state) {
    const std::string text = sample_text("parameters.json");
    for (auto _ : state) {
        Diagnostics d("parameters.json");
        auto file = parse_graph(text, "parameters.json", d);
        benchmark::DoNotOptimize(file);
    }
}
BENCHMARK(BM_Batch_ParseGraph)->Unit(benchmark::kMicrosecond);

void BM_Batch_CompileParsedGraph(benchmark::State& state) {
    const std::string text = sample_text("parameters.json");
    Diagnostics pd("parameters.json");
    const auto file = parse_graph(text, "parameters.json", pd);
    if (!file) std::abort();
    CompileOptions options;
    options.overrides = {{"grain", "8"}, {"seed", "3"}};
    for (auto _ : state) {
        Diagnostics d("parameters.json");
        auto program = compile(*file, builtin_nodes(), d, options);
        benchmark::DoNotOptimize(program.get());
    }
}
BENCHMARK(BM_Batch_CompileParsedGraph)->Unit(benchmark::kMicrosecond);

void BM_Batch_Bake64(benchmark::State& state) {
    bench::time_bake_2d(state, *bench::compile_or_die(sample_text("parameters.json")), 64);
}
BENCHMARK(BM_Batch_Bake64)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace texgraph
