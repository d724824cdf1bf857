#pragma once
// What the benchmark files share: compiling a graph (or aborting with its diagnostics) and
// timing whole bakes on one thread into a reused image or volume. Items per second are
// samples (pixels or voxels) per second.

#include <benchmark/benchmark.h>

#include <strings.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "nodes/nodes.hpp"
#include "noise/perlin.hpp"

namespace texgraph::bench {

inline std::unique_ptr<Program> compile_or_die(const std::string& text) {
    Diagnostics d("bench.json");
    auto p = compile_text(text, "bench.json", builtin_nodes(), d);
    if (!p) {
        std::fprintf(stderr, "%s", d.format().c_str());
        std::abort();
    }
    return p;
}

/// Times bake_2d of `p` at size x size on one thread (the image allocated and faulted in
/// once, before the timing).
inline void time_bake_2d(benchmark::State& state, const Program& p, int size) {
    BakeOptions o;
    o.width = o.height = size;
    o.threads = 1;
    std::vector<BakedImage> images;
    bake_2d(p, o, images);
    for (auto _ : state) {
        bake_2d(p, o, images);
        benchmark::DoNotOptimize(images[0].image.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t{size} * size);
    state.SetLabel(noise::simd_target_active());
}

/// Times bake_3d of `p` over size^3 voxel centres of the unit box on one thread.
inline void time_bake_3d(benchmark::State& state, const Program& p, int size) {
    VolumeBakeOptions o;
    o.width = o.height = o.depth = size;
    o.threads = 1;
    std::vector<BakedVolume> volumes;
    bake_3d(p, o, volumes);
    for (auto _ : state) {
        bake_3d(p, o, volumes);
        benchmark::DoNotOptimize(volumes[0].volume.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t{size} * size * size);
    state.SetLabel(noise::simd_target_active());
}

/// The environment variable that forces the noise kernels onto one instruction set by its
/// Highway name (AVX3_DL, AVX3, AVX2, SSE4, SSSE3, EMU128 or SCALAR, as the labels print
/// them; case-insensitive). The FastNoise2 peer cases force FastNoise2's dispatch to the
/// matching level.
inline constexpr const char* kSimdTargetEnv = "TEXGRAPH_SIMD_TARGET";

/// Applies kSimdTargetEnv when it is set and not empty. False (after a message listing the
/// targets this CPU runs) when it names none of them.
inline bool force_simd_target_from_env() {
    const char* want = std::getenv(kSimdTargetEnv);
    if (!want || !*want) return true;
    const std::vector<const char*> targets = noise::simd_targets_available();
    for (size_t i = 0; i < targets.size(); ++i)
        if (strcasecmp(targets[i], want) == 0) {
            noise::simd_force_target(static_cast<int>(i));
            return true;
        }
    std::string names;
    for (const char* t : targets) names += std::string(names.empty() ? "" : ", ") + t;
    std::fprintf(stderr, "%s=%s: not an instruction set of this CPU's kernels (available: %s)\n",
                 kSimdTargetEnv, want, names.c_str());
    return false;
}

}  // namespace texgraph::bench
