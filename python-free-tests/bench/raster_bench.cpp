// The preview rasterizer (BM_Raster_*): one 1024^2 frame of a 262k-triangle sphere (512
// meridians, 257 parallels) with a trilinear 1024^2 texture and Blinn-Phong shading, on
// every core; with a 2048^2 shadow map whose depth pass is drawn again in each frame (as a
// real-time renderer does; `texgraph preview --shadows` draws it once per run); the shadow
// map's depth pass alone; and the scan conversion alone. CPU time is the process's (every
// thread). Both passes reuse their buffers from frame to frame (RenderScratch,
// ShadowMap::update). Items per second are frames per
// second.

#include <benchmark/benchmark.h>

#include <memory>

#include "raster/raster.hpp"
#include "raster_scene.hpp"

namespace texgraph {
namespace {

using bench::bench_closed;
using bench::bench_sphere;
using bench::bench_texture;

void BM_Raster_Sphere262k_Trilinear_1024(benchmark::State& state) {
    (void)bench_texture();  // built before the timing
    Scene scene;
    scene.mesh = &bench_sphere();
    scene.texture = &bench_texture();
    // The sphere's back faces are not drawn in either pass.
    scene.closed = &bench_closed();
    RenderOptions o;
    o.width = o.height = 1024;
    const Camera cam;
    RenderScratch scratch;  // reused from frame to frame, as a turntable does
    RenderScratch shadow_scratch;
    ShadowOptions so;
    so.resolution = 2048;
    so.closed = &bench_closed();
    std::unique_ptr<ShadowMap> sm;
    Image img;  // the framebuffer, drawn over each frame
    for (auto _ : state) {
        if (state.range(0)) {
            // The depth pass is drawn again every frame (into the memory of the last one).
            if (sm)
                sm->update(bench_sphere(), o.light_dir, &shadow_scratch);
            else
                sm = std::make_unique<ShadowMap>(bench_sphere(), o.light_dir, so, &shadow_scratch);
            scene.shadows = sm.get();
        }
        render(scene, cam, o, img, &scratch);
        benchmark::DoNotOptimize(img.data());
    }
    state.SetItemsProcessed(state.iterations());
    state.counters["triangles"] = static_cast<double>(bench_sphere().triangle_count());
}
BENCHMARK(BM_Raster_Sphere262k_Trilinear_1024)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("shadows")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_Raster_Sphere262k_ShadowPass_2048(benchmark::State& state) {
    const RenderOptions o;
    ShadowOptions so;
    so.resolution = 2048;
    so.closed = &bench_closed();
    RenderScratch scratch;
    ShadowMap sm(bench_sphere(), o.light_dir, so, &scratch);
    for (auto _ : state) {
        sm.update(bench_sphere(), o.light_dir, &scratch);
        benchmark::DoNotOptimize(&sm);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Raster_Sphere262k_ShadowPass_2048)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_Raster_Sphere262k_ScanOnly_1024(benchmark::State& state) {
    const Mesh& m = bench_sphere();
    const glm::dmat4 vp = camera_matrix(Camera{}, 1.0);
    std::vector<glm::vec4> clip;
    for (const auto& p : m.positions) clip.emplace_back(vp * glm::dvec4(glm::dvec3(p), 1.0));
    std::vector<RasterTriangle> tris;
    SetupScratch setup;
    RasterBuffer b;
    for (auto _ : state) {
        setup_triangles(clip, m.indices, 1024, 1024, tris, setup);
        rasterize(tris, 1024, 1024, b);
        benchmark::DoNotOptimize(b.depth.data());
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Raster_Sphere262k_ScanOnly_1024)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace texgraph
