// FastNoise2 as a peer of BM_Graph_Perlin2D, _Fbm2D_6, _Perlin3D and _Fbm3D_6 and of the other
// noises it also has (simplex, value, cellular F1, domain warp; BM_Graph_* of noise_bench.cpp): the same
// grids (1024^2 samples in 2D, 128^3 in 3D), frequency 0.02 per sample, 6-octave fBm with
// lacunarity 2 and gain 0.5, one thread, every sample written to a full-size array by
// GenUniformGrid2D / 3D. Built only when CMake is given -DTEXGRAPH_FASTNOISE2_DIR (a
// FastNoise2 checkout, never part of this repository). TEXGRAPH_SIMD_TARGET forces
// FastNoise2's dispatch to the level matching texgraph's target (AVX3* -> AVX512,
// AVX2 -> AVX2, SSE4 -> SSE41, SSSE3 -> SSSE3, EMU128 and SCALAR -> SCALAR); unset, both
// libraries take their best. The label names the level FastNoise2 actually ran.

#include <benchmark/benchmark.h>
#include <strings.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "FastNoise/FastNoise.h"
#include "bench_util.hpp"

namespace texgraph {
namespace {

constexpr int k2D = 1024;
constexpr int k3D = 128;
constexpr float kFreq = 0.02f;

FastSIMD::FeatureSet fastnoise2_level() {
    const char* want = std::getenv(bench::kSimdTargetEnv);
    if (!want || !*want) return FastSIMD::FeatureSet::Max;
    if (strncasecmp(want, "AVX3", 4) == 0) return FastSIMD::FeatureSet::AVX512;
    if (strcasecmp(want, "AVX2") == 0) return FastSIMD::FeatureSet::AVX2;
    if (strcasecmp(want, "SSE4") == 0) return FastSIMD::FeatureSet::SSE41;
    if (strcasecmp(want, "SSSE3") == 0) return FastSIMD::FeatureSet::SSSE3;
    if (strcasecmp(want, "SSE2") == 0) return FastSIMD::FeatureSet::SSE2;
    return FastSIMD::FeatureSet::SCALAR;
}

/// The FastNoise2 generators measured: Perlin (alone or in 6-octave fBm), Simplex (OpenSimplex2's
/// lattices in 1.1.1), SuperSimplex (OpenSimplex2S), Value, CellularDistance (F1, Euclidean, its
/// largest grid jitter 1) and DomainWarpGradient over Perlin.
enum class Kind { Perlin, Simplex, SuperSimplex, Value, Cellular, DomainWarp };

/// Every generator at unit frequency (FastNoise2's default feature scale is 100), so the grid's
/// step of 0.02 per sample is the lattice frequency, as in BM_Graph_*.
FastNoise::SmartNode<> make_generator(Kind kind, int octaves) {
    const FastSIMD::FeatureSet level = fastnoise2_level();
    FastNoise::SmartNode<> base;
    switch (kind) {
        case Kind::Perlin:
        case Kind::DomainWarp: {
            auto g = FastNoise::New<FastNoise::Perlin>(level);
            if (g) g->SetScale(1.0f);
            base = g;
            break;
        }
        case Kind::Simplex: {
            auto g = FastNoise::New<FastNoise::Simplex>(level);
            if (g) g->SetScale(1.0f);
            base = g;
            break;
        }
        case Kind::SuperSimplex: {
            auto g = FastNoise::New<FastNoise::SuperSimplex>(level);
            if (g) g->SetScale(1.0f);
            base = g;
            break;
        }
        case Kind::Value: {
            auto g = FastNoise::New<FastNoise::Value>(level);
            if (g) g->SetScale(1.0f);
            base = g;
            break;
        }
        case Kind::Cellular: {
            auto g = FastNoise::New<FastNoise::CellularDistance>(level);
            if (g) {
                g->SetScale(1.0f);
                g->SetDistanceFunction(FastNoise::DistanceFunction::Euclidean);
                g->SetGridJitter(1.0f);
                g->SetDistanceIndex0(0);
                g->SetReturnType(FastNoise::CellularDistance::ReturnType::Index0);
            }
            base = g;
            break;
        }
    }
    if (!base) return {};
    if (kind == Kind::DomainWarp) {
        // One warp octave at the noise's frequency, moving positions by up to one lattice cell;
        // BM_Graph_DomainWarp* warps by the same amount.
        auto warp = FastNoise::New<FastNoise::DomainWarpGradient>(level);
        warp->SetSource(base);
        warp->SetScale(1.0f);
        warp->SetWarpAmplitude(1.0f);
        return warp;
    }
    if (octaves == 0) return base;
    auto fbm = FastNoise::New<FastNoise::FractalFBm>(level);
    fbm->SetSource(base);
    fbm->SetOctaveCount(octaves);
    fbm->SetGain(0.5f);
    fbm->SetLacunarity(2.0f);
    return fbm;
}

void fastnoise2(benchmark::State& state, int dims, Kind kind, int octaves = 0) {
    const FastNoise::SmartNode<> gen = make_generator(kind, octaves);
    if (!gen) {
        // FastNoise2 1.1.1's CMake builds SSE2, SSE4.1, AVX2 and AVX-512 on x86, no SCALAR
        // (docs/performance.md says how to add it).
        state.SkipWithError("FastNoise2 was not compiled for the requested SIMD level");
        return;
    }
    const int side = dims == 2 ? k2D : k3D;
    const size_t count = dims == 2 ? size_t{k2D} * k2D : size_t{k3D} * k3D * k3D;
    std::vector<float> out(count);
    for (auto _ : state) {
        if (dims == 2)
            gen->GenUniformGrid2D(out.data(), 0.0f, 0.0f, side, side, kFreq, kFreq, 1337);
        else
            gen->GenUniformGrid3D(out.data(), 0.0f, 0.0f, 0.0f, side, side, side, kFreq, kFreq, kFreq, 1337);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(count));
    state.SetLabel(FastSIMD::GetFeatureSetString(gen->GetActiveFeatureSet()));
}

void BM_FastNoise2_Perlin2D(benchmark::State& s) { fastnoise2(s, 2, Kind::Perlin); }
void BM_FastNoise2_Fbm2D_6(benchmark::State& s) { fastnoise2(s, 2, Kind::Perlin, 6); }
void BM_FastNoise2_Perlin3D(benchmark::State& s) { fastnoise2(s, 3, Kind::Perlin); }
void BM_FastNoise2_Fbm3D_6(benchmark::State& s) { fastnoise2(s, 3, Kind::Perlin, 6); }
void BM_FastNoise2_Simplex2D(benchmark::State& s) { fastnoise2(s, 2, Kind::Simplex); }
void BM_FastNoise2_Simplex3D(benchmark::State& s) { fastnoise2(s, 3, Kind::Simplex); }
void BM_FastNoise2_SuperSimplex2D(benchmark::State& s) { fastnoise2(s, 2, Kind::SuperSimplex); }
void BM_FastNoise2_SuperSimplex3D(benchmark::State& s) { fastnoise2(s, 3, Kind::SuperSimplex); }
void BM_FastNoise2_Value2D(benchmark::State& s) { fastnoise2(s, 2, Kind::Value); }
void BM_FastNoise2_Value3D(benchmark::State& s) { fastnoise2(s, 3, Kind::Value); }
void BM_FastNoise2_Cellular2D(benchmark::State& s) { fastnoise2(s, 2, Kind::Cellular); }
void BM_FastNoise2_Cellular3D(benchmark::State& s) { fastnoise2(s, 3, Kind::Cellular); }
void BM_FastNoise2_DomainWarp2D(benchmark::State& s) { fastnoise2(s, 2, Kind::DomainWarp); }
void BM_FastNoise2_DomainWarp3D(benchmark::State& s) { fastnoise2(s, 3, Kind::DomainWarp); }
BENCHMARK(BM_FastNoise2_Perlin2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Fbm2D_6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Perlin3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Fbm3D_6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Simplex2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Simplex3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_SuperSimplex2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_SuperSimplex3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Value2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Value3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Cellular2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_Cellular3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_DomainWarp2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastNoise2_DomainWarp3D)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace texgraph
