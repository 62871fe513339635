// Self-penetration (float32, as in the fit): detection (grid broad phase + exact test) and the cone penalty's
// forward + backward, at rest and with the left forearm pushed through the chest, on the stand-in body (SMPL-X's
// vertex count). Arguments: pose (0 rest, 1 arm through torso); BM_EnergyBackward also: evaluation (0 the CPU node,
// 1 the tensor ops of other devices).
#include <benchmark/benchmark.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <array>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/lift/self_penetration.h"

namespace {

using genzi::lift::SelfCollisions;

struct Bodies {
  at::Tensor faces, rest, arm_through_torso;
};

Bodies make_bodies(const genzi::NpzArchive& archive) {
  torch::NoGradGuard no_grad;
  const genzi::body::BodyModel model(genzi::body::model_data_from_npz(archive, "body.npz", {.dtype = at::kFloat}));
  genzi::body::BodyParams params;
  params.body_pose = torch::zeros({1, 21, 3});
  Bodies b;
  b.faces = model.faces();
  b.rest = model.forward(params).vertices[0].contiguous();
  params.body_pose[0][15][1] = -1.5;  // left shoulder (joint 16): the arm forward
  params.body_pose[0][17][1] = -2.3;  // left elbow (joint 18): the forearm folded back into the chest
  b.arm_through_torso = model.forward(params).vertices[0].contiguous();
  return b;
}

const Bodies& bodies(const benchmark::State&) {
  static const Bodies standin = make_bodies(genzi::body::make_standin_model());
  return standin;
}

const at::Tensor& pose_vertices(const benchmark::State& state) {
  return state.range(0) == 0 ? bodies(state).rest : bodies(state).arm_through_torso;
}

void report(benchmark::State& state, const SelfCollisions& found) {
  state.counters["pairs"] = static_cast<double>(found.pairs.size(0));
  state.counters["candidates"] = static_cast<double>(found.candidates);
  state.counters["faces"] = static_cast<double>(bodies(state).faces.size(0));
  state.SetLabel(state.range(0) == 0 ? "rest" : "arm_through_torso");
}

void BM_Detect(benchmark::State& state) {
  const at::Tensor& vertices = pose_vertices(state);
  SelfCollisions found;
  for (auto _ : state) {
    found = genzi::lift::find_self_collisions(vertices, bodies(state).faces);
    benchmark::DoNotOptimize(found.pairs.data_ptr());
  }
  report(state, found);
}
BENCHMARK(BM_Detect)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The fit's detector on a body that has not moved since its last search: the candidates are reused.
void BM_DetectReused(benchmark::State& state) {
  const at::Tensor& vertices = pose_vertices(state);
  genzi::lift::SelfCollisionDetector detector(bodies(state).faces);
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

// The fit's usual case: the body moves beyond the reuse margin between calls, so candidates cannot be reused.
// The vertices walk back and forth along 32 steps from rest to the arm through the torso (about 1 cm a step for
// the forearm): mostly exact searches, with a candidate search every
// IntersectingTriangleTracker::kExactSearchesBeforeRetry + 1 calls.
void BM_DetectMoved(benchmark::State& state) {
  genzi::lift::SelfCollisionDetector detector(bodies(state).faces);
  constexpr int kSteps = 32;
  std::vector<at::Tensor> path;
  for (int k = 0; k <= kSteps; ++k) {
    const double t = static_cast<double>(k) / kSteps;
    path.push_back((bodies(state).rest * (1 - t) + bodies(state).arm_through_torso * t).contiguous());
  }
  SelfCollisions found;
  int64_t calls = 0;
  for (auto _ : state) {
    const int64_t phase = calls++ % (2 * kSteps);
    found = detector.detect(path[static_cast<std::size_t>(phase <= kSteps ? phase : 2 * kSteps - phase)]);
    benchmark::DoNotOptimize(found.pairs.data_ptr());
  }
  report(state, found);
  state.SetLabel("walk from rest to arm_through_torso");
  state.counters["rebuilds_per_call"] = static_cast<double>(detector.rebuilds()) / static_cast<double>(calls);
  state.counters["exact_per_call"] = static_cast<double>(detector.exact_searches()) / static_cast<double>(calls);
}
BENCHMARK(BM_DetectMoved)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_EnergyBackward(benchmark::State& state) {
  const at::Tensor vertices = pose_vertices(state).clone().requires_grad_(true);
  const SelfCollisions found = genzi::lift::find_self_collisions(vertices, bodies(state).faces);
  // Second argument: 0 the CPU's autograd node, 1 the tensor ops of other devices.
  const auto evaluation = state.range(1) == 0 ? genzi::lift::PenaltyEvaluation::automatic
                                              : genzi::lift::PenaltyEvaluation::tensor_ops;
  double value = 0;
  for (auto _ : state) {
    const at::Tensor energy = genzi::lift::self_penetration_energy(vertices, bodies(state).faces, found.pairs, {}, evaluation);
    if (energy.requires_grad()) energy.backward();
    value = energy.item<double>();
  }
  report(state, found);
  state.counters["energy"] = value;
}
BENCHMARK(BM_EnergyBackward)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
