// SMPL-X forward + backward as the fit uses it: the full-size layout (10475 vertices, 20908 faces, 400 shape
// and 486 pose-corrective directions) generated in C++ by tests/body/synthetic_model.cpp, GenZI's settings
// (10 betas, 10 expression, 12 PCA hand components over the mean), float32 on the CPU, gradients for the
// parameters the fit optimises (transl, global_orient, body_pose, betas). Two intra-op threads unless
// --threads N is given. Figures are in bench/README.md.
#include <benchmark/benchmark.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <cstring>
#include <string>

#include "genzi/body/body_model.h"
#include "genzi/body/rotations.h"
#include "genzi/core/runtime.h"
#include "synthetic_model.h"

namespace {

using namespace genzi::body;

const BodyModel& full_size_model() {
  static const BodyModel model = [] {
    genzi::test::SyntheticSpec spec;
    spec.vertices = 10475;
    spec.faces = 20908;
    spec.shape_components = 400;
    spec.standin = true;  // random vertex-joint ids; the official ids would do as well at this size
    return BodyModel(model_data_from_npz(genzi::test::synthetic_model_npz(spec), "synthetic_SMPLX_NEUTRAL.npz"),
                     {.num_betas = 10, .num_expression = 10, .use_pca = true, .num_pca_comps = 12, .flat_hand_mean = false});
  }();
  return model;
}

BodyParams fit_params(int64_t batch, bool requires_grad) {
  at::manual_seed(1);
  BodyParams p;
  p.transl = at::randn({batch, 3}).requires_grad_(requires_grad);
  p.global_orient = at::randn({batch, 3}).requires_grad_(requires_grad);
  p.body_pose = (at::randn({batch, 63}) * 0.3).requires_grad_(requires_grad);
  p.betas = at::randn({batch, 10}).requires_grad_(requires_grad);
  return p;  // hands, jaw, eyes and expression stay zero, as in the reference fit
}

void BM_ForwardBackward(benchmark::State& state) {
  const BodyModel& model = full_size_model();
  const BodyParams p = fit_params(state.range(0), true);
  for (auto _ : state) {
    const BodyOutput out = model.forward(p);
    // Touch every output so the backward pass runs through vertices, joints and landmarks.
    (out.vertices.square().sum() + out.joints.square().sum()).backward();
    for (const at::Tensor* t : {&p.transl, &p.global_orient, &p.body_pose, &p.betas}) t->grad().zero_();
  }
  state.counters["bodies/s"] = benchmark::Counter(static_cast<double>(state.range(0) * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ForwardBackward)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Forward(benchmark::State& state) {
  const BodyModel& model = full_size_model();
  const BodyParams p = fit_params(state.range(0), false);
  torch::NoGradGuard no_grad;
  for (auto _ : state) benchmark::DoNotOptimize(model.forward(p).vertices.data_ptr());
  state.counters["bodies/s"] = benchmark::Counter(static_cast<double>(state.range(0) * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Forward)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

// The fit's pass (lift/fit.cpp): rotations straight from the 6D / axis-angle parameters, batch 1, with the jaw,
// eyes and hands held constant. Arg 0: the full model; arg 1: with_constant_joints(22), which multiplies only the
// body joints' 189 of the 486 pose-corrective rows.
void BM_FitPass(benchmark::State& state) {
  const BodyModel& full = full_size_model();
  torch::NoGradGuard no_grad_setup;
  const at::Tensor rest = axis_angle_to_matrix(full.full_pose(BodyParams{}));  // (1, 55, 3, 3), mean hands
  const at::Tensor tail = rest.slice(1, 22);
  const BodyModel constant = full.with_constant_joints(22, tail);
  const BodyModel& model = state.range(0) ? constant : full;
  const BodyParams p = fit_params(1, true);
  for (auto _ : state) {
    torch::AutoGradMode grad(true);
    const at::Tensor rotations = at::cat({axis_angle_to_matrix(p.global_orient).unsqueeze(1),
                                          axis_angle_to_matrix(p.body_pose.view({1, 21, 3})), tail}, 1);
    const BodyOutput out = model.forward_rotations(rotations, p.betas, {}, p.transl);
    (out.vertices.square().sum() + out.joints.square().sum()).backward();
    for (const at::Tensor* t : {&p.transl, &p.global_orient, &p.body_pose, &p.betas}) t->grad().zero_();
  }
  state.SetLabel(state.range(0) ? "constant joints 22..54" : "full model");
}
BENCHMARK(BM_FitPass)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  genzi::runtime::ensure_startup_environment(argc, argv);
  int threads = 2;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::stoi(argv[i + 1]);
  genzi::runtime::configure_threads(threads);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
