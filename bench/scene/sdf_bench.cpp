// RayIndex and SDF build on a 1 M-triangle furnished room: the default 4 x 4 x 3 m box at 2 cm (201 x 201 x 151
// nodes). Peak RSS (getrusage) is reported as a counter; it is the process peak, so run one benchmark per process
// (--benchmark_filter) for a clean figure. Also the fit's differentiable SDF sampling (SdfTensor) of a body's
// vertices, forward and backward.
#include <benchmark/benchmark.h>
#include <torch/types.h>
#include <torch/utils.h>

#include "process_usage.h"

#include "genzi/core/log.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"
#include "genzi/scene/sdf_torch.h"
#include "procedural_scene.h"

namespace {

using genzi::scene::RayIndex;

const genzi::scene::TriangleMesh& room() {
  static const genzi::scene::TriangleMesh mesh = genzi::bench::make_furnished_room(1'000'000);
  return mesh;
}

void BM_RayIndexBuild(benchmark::State& state) {
  const auto& mesh = room();
  for (auto _ : state) {
    RayIndex index(mesh);
    benchmark::DoNotOptimize(index);
  }
  state.counters["triangles"] = static_cast<double>(mesh.num_faces());
  state.counters["peak_rss_MiB"] = genzi::bench::peak_rss_mib();
}
BENCHMARK(BM_RayIndexBuild)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_SdfBuild(benchmark::State& state) {
  genzi::log::set_level(genzi::log::Level::debug);  // phase timings
  const auto& mesh = room();
  const RayIndex index(mesh);
  const auto sign = state.range(0) ? genzi::scene::SignMethod::rays : genzi::scene::SignMethod::none;
  for (auto _ : state) {
    const auto grid = genzi::scene::build_sdf(index, {4.0, 3.0, 1.5}, {4.0, 4.0, 3.0}, 0.02, sign);
    benchmark::DoNotOptimize(grid.values.data());
    state.counters["voxels"] = static_cast<double>(grid.num_voxels());
  }
  state.counters["triangles"] = static_cast<double>(mesh.num_faces());
  state.counters["peak_rss_MiB"] = genzi::bench::peak_rss_mib();
}
BENCHMARK(BM_SdfBuild)->Arg(1)->Arg(0)->ArgName("signed")->Unit(benchmark::kMillisecond)->Iterations(1);

// The fit's scene terms sample the SDF at every vertex each step: SMPL-X's 10,475 vertices (the argument), a grid
// of the default size with smooth values, points inside it; value and gradient with respect to the points.
void BM_SdfSampleBackward(benchmark::State& state) {
  genzi::scene::SdfGrid grid;
  grid.min = {0, 0, 0};
  grid.max = {4, 4, 3};
  grid.dim_x = 201, grid.dim_y = 201, grid.dim_z = 151;
  grid.values.resize(grid.num_voxels());
  for (int x = 0; x < grid.dim_x; ++x)
    for (int y = 0; y < grid.dim_y; ++y)
      for (int z = 0; z < grid.dim_z; ++z) grid.values[grid.index(x, y, z)] = 0.02f * float(z) - 0.5f + 0.001f * float(x % 7);
  const genzi::scene::SdfTensor sdf(grid, torch::kCPU);
  torch::manual_seed(0);
  const at::Tensor points = (torch::rand({state.range(0), 3}) * torch::tensor({4.0f, 4.0f, 3.0f})).requires_grad_(true);
  for (auto _ : state) {
    const at::Tensor value = sdf.sample(points);
    value.square().sum().backward();
    points.mutable_grad() = at::Tensor();
  }
  state.counters["points"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_SdfSampleBackward)->Arg(10475)->Unit(benchmark::kMillisecond);

}  // namespace
