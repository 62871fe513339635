// Renderer speed: 16 views at 512 x 512 with 4 samples per pixel of a ~1 M-triangle procedural room (the target:
// <= 3 s on 2 cores), plus one view of the shared FZK house when it is present. Peak memory is reported as
// max_rss_mb (the whole process, including the scene and its BVH).
#include <benchmark/benchmark.h>

#include "process_usage.h"

#include <cmath>

#include "genzi/core/runtime.h"
#include "genzi/render/renderer.h"
#include "genzi/scene/ray_index.h"
#include "genzi/views/candidates.h"
#include "procedural_scene.h"

namespace {

using namespace genzi;

// 16 cameras around the room's centre, 2 m away in the 0..30 degree elevation band, as views::select places them.
std::vector<geometry::Camera> sixteen_views(const Eigen::Vector3d& target) {
  views::ViewOptions options;
  const auto candidates = views::candidate_eyes(target, std::nullopt, options);
  std::vector<geometry::Camera> cameras;
  for (std::size_t k = 0; k < 16; ++k) cameras.push_back(options.camera(candidates[k * candidates.size() / 16].eye, target));
  return cameras;
}

void BM_Render16Views1MTriangles(benchmark::State& state) {
  static const scene::Scene room = test::make_dense_room(1'000'000);
  static const scene::RayIndex index(room.mesh);
  const render::Renderer renderer(index, {render::Appearance::of_scene(room)});
  render::RenderSettings settings;
  settings.samples_per_pixel = int(state.range(0));
  // Args: samples per pixel, and whether a point light (under the ceiling) casts shadows.
  if (state.range(1) != 0) {
    settings.point_light = render::PointLight{{0.f, 0.f, 2.8f}, {1.f, 1.f, 1.f}, 5.f};
    settings.shadows = true;
  }
  const auto cameras = sixteen_views({0.0, 0.0, 0.6});
  std::size_t covered = 0;
  const double cpu_start = bench::process_cpu_seconds();
  for (auto _ : state) {
    for (const auto& camera : cameras) {
      const render::RenderOutput out = renderer.render(camera, settings);
      covered += out.mask.data[out.mask.data.size() / 2];
      benchmark::DoNotOptimize(out.rgb.data.data());
    }
  }
  state.counters["cpu_s_all_threads"] = (bench::process_cpu_seconds() - cpu_start) / double(state.iterations());
  state.counters["triangles"] = double(room.mesh.num_faces());
  state.counters["Mrays_per_s"] = benchmark::Counter(16.0 * 512 * 512 * settings.samples_per_pixel * 1e-6,
                                                     benchmark::Counter::kIsIterationInvariantRate);
  state.counters["max_rss_mb"] = bench::peak_rss_mib();
  benchmark::DoNotOptimize(covered);
}
BENCHMARK(BM_Render16Views1MTriangles)->Args({4, 0})->Args({1, 0})->Args({4, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BuildRayIndex1MTriangles(benchmark::State& state) {
  static const scene::Scene room = test::make_dense_room(1'000'000);
  for (auto _ : state) {
    const scene::RayIndex index(room.mesh);
    benchmark::DoNotOptimize(&index);
  }
  state.counters["max_rss_mb"] = bench::peak_rss_mib();
}
BENCHMARK(BM_BuildRayIndex1MTriangles)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  genzi::runtime::init(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
