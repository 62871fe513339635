// View selection speed: the local patch and the ranking of ~63 candidates, on the procedural room (a few
// thousand triangles, big faces subdivided by the patch) and on a ~1 M-triangle version of it.
#include <benchmark/benchmark.h>

#include "process_usage.h"

#include "genzi/core/runtime.h"
#include "genzi/scene/local_patch.h"
#include "genzi/scene/ray_index.h"
#include "genzi/views/select.h"
#include "procedural_scene.h"

namespace {

using namespace genzi;

const scene::Scene& scene_with(std::size_t triangles) {
  static const scene::Scene small = test::make_room();
  static const scene::Scene dense = test::make_dense_room(1'000'000);
  return triangles > 100'000 ? dense : small;
}

void BM_SelectViews(benchmark::State& state) {
  const scene::Scene& room = scene_with(std::size_t(state.range(0)));
  const scene::RayIndex index(room.mesh);
  const views::ViewOptions options;
  std::size_t kept = 0;
  for (auto _ : state) kept += views::select_views(room, index, test::room_stool_seat, options).views.size();
  state.counters["triangles"] = double(room.mesh.num_faces());
  state.counters["views"] = double(kept) / double(state.iterations());
  state.counters["max_rss_mb"] = bench::peak_rss_mib();
}
BENCHMARK(BM_SelectViews)->Arg(0)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LocalPatch(benchmark::State& state) {
  const scene::Scene& room = scene_with(std::size_t(state.range(0)));
  const Eigen::Vector3f p = test::room_stool_seat.cast<float>();
  std::size_t cells = 0;
  for (auto _ : state) cells += scene::find_local_patch(room.mesh, p)->cells().size();
  benchmark::DoNotOptimize(cells);
}
BENCHMARK(BM_LocalPatch)->Arg(0)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  genzi::runtime::init(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
