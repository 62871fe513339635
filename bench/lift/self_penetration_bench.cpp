// Self-penetration on the stand-in body (float32, as in the fit): detection (Embree broad phase + exact test)
// and the cone penalty's forward + backward, at rest and with the left forearm pushed through the chest.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <array>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/lift/self_penetration.h"

namespace {

using genzi::lift::SelfCollisions;

struct Bodies {
  at::Tensor faces, rest, arm_through_torso;
};

const Bodies& bodies() {
  static const Bodies cached = [] {
    torch::NoGradGuard no_grad;
    const genzi::body::BodyModel model(
        genzi::body::model_data_from_npz(genzi::body::make_standin_model(), "standin.npz", {.dtype = at::kFloat}));
    genzi::body::BodyParams params;
    params.body_pose = torch::zeros({1, 21, 3});
    Bodies b;
    b.faces = model.faces();
    b.rest = model.forward(params).vertices[0].contiguous();
    params.body_pose[0][15][1] = -1.5;  // left shoulder (joint 16): the arm forward
    params.body_pose[0][17][1] = -2.3;  // left elbow (joint 18): the forearm folded back into the chest
    b.arm_through_torso = model.forward(params).vertices[0].contiguous();
    return b;
  }();
  return cached;
}

const at::Tensor& pose_vertices(int64_t which) { return which == 0 ? bodies().rest : bodies().arm_through_torso; }

void report(benchmark::State& state, const SelfCollisions& found) {
  state.counters["pairs"] = static_cast<double>(found.pairs.size(0));
  state.counters["candidates"] = static_cast<double>(found.candidates);
  state.counters["faces"] = static_cast<double>(bodies().faces.size(0));
  state.SetLabel(state.range(0) == 0 ? "rest" : "arm_through_torso");
}

void BM_Detect(benchmark::State& state) {
  const at::Tensor& vertices = pose_vertices(state.range(0));
  SelfCollisions found;
  for (auto _ : state) {
    found = genzi::lift::find_self_collisions(vertices, bodies().faces);
    benchmark::DoNotOptimize(found.pairs.data_ptr());
  }
  report(state, found);
}
BENCHMARK(BM_Detect)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The fit's detector on a body that has not moved since its last search: the candidates are reused.
void BM_DetectReused(benchmark::State& state) {
  const at::Tensor& vertices = pose_vertices(state.range(0));
  genzi::lift::SelfCollisionDetector detector(bodies().faces);
  SelfCollisions found = detector.detect(vertices);
  for (auto _ : state) {
    found = detector.detect(vertices);
    benchmark::DoNotOptimize(found.pairs.data_ptr());
  }
  report(state, found);
  state.counters["rebuilds"] = static_cast<double>(detector.rebuilds());
  state.counters["cached"] = static_cast<double>(detector.cached_candidates());
}
BENCHMARK(BM_DetectReused)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_EnergyBackward(benchmark::State& state) {
  const at::Tensor vertices = pose_vertices(state.range(0)).clone().requires_grad_(true);
  const SelfCollisions found = genzi::lift::find_self_collisions(vertices, bodies().faces);
  double value = 0;
  for (auto _ : state) {
    const at::Tensor energy = genzi::lift::self_penetration_energy(vertices, bodies().faces, found.pairs);
    if (energy.requires_grad()) energy.backward();
    value = energy.item<double>();
  }
  report(state, found);
  state.counters["energy"] = value;
}
BENCHMARK(BM_EnergyBackward)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
