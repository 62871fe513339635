// The fit loop: the trace and the frozen view logits of sub-stage 0, fixed view weights, the stop on a
// non-finite term with the last good state kept, and the input checks. Convergence to a ground truth is
// tested with the synthetic cases (synthetic_test.cpp).
#include "genzi/lift/fit.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <cmath>
#include <limits>

#include "genzi/body/initial_state.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"
#include "test_errors.h"

namespace genzi::lift {
namespace {

const body::BodyModel& standin() {
  static const body::BodyModel model(body::model_data_from_npz(body::make_standin_model(), "stand-in"),
                                     body::BodyModelOptions{.num_pca_comps = 12});
  return model;
}

// Six cameras 2.5 m around a body standing at the origin (world +z up), and the exact projections of a
// slightly posed ground truth as targets.
struct Scenario {
  std::vector<geometry::Camera> cameras;
  std::vector<ViewTargets> targets;
  FitState init;
};

Scenario scenario() {
  Scenario s;
  const Eigen::Vector3d centre(0, 0, 0.9);
  for (int i = 0; i < 6; ++i) {
    const double a = 2 * M_PI * i / 6;
    geometry::Camera c;
    c.eye = centre + Eigen::Vector3d(2.5 * std::cos(a), 2.5 * std::sin(a), 0.4);
    c.look_at = centre;
    s.cameras.push_back(c);
  }
  const Eigen::Matrix3d r0 = body::placement_rotation(body::kPlacementAxes, body::kSketchfabPlacementAngles);
  torch::NoGradGuard no_grad;
  const at::Tensor pose = torch::zeros({1, 63});
  pose[0][3 * 0] = -0.4;  // left hip flexion
  pose[0][3 * 3] = 0.6;   // left knee
  const at::Tensor orient = torch::tensor({M_PI / 2 * 1.0, 0.0, 0.0}).reshape({1, 3});
  body::BodyParams gt;
  gt.global_orient = orient;
  gt.body_pose = pose;
  const body::BodyOutput out = standin().forward(gt);
  const auto joints = fit_target_joints();
  for (std::size_t v = 0; v < s.cameras.size(); ++v) {
    ViewTargets t;
    t.view = static_cast<int>(v);
    for (int j = 0; j < kNumFitTargets; ++j) {
      const at::Tensor p = out.joints[0][joints[j]].to(torch::kDouble);
      const Eigen::Vector2d px = s.cameras[v].project({p[0].item<double>(), p[1].item<double>(), p[2].item<double>()});
      t.xy[j] = px / 512.0;
      t.score[j] = 0.9;
    }
    s.targets.push_back(t);
  }
  s.init = FitState::initial(Eigen::Vector3d(0.1, 0.0, 0.1), r0, body::PoseSpace::axis_angle, 10);
  return s;
}

FitOptions short_options(int per_substage) {
  Config config = Config::defaults();
  const std::string n = std::to_string(per_substage);
  config.set("lift.steps", "[" + n + ", " + n + ", " + n + ", " + n + "]");
  config.set("lift.log_every", "10");
  return FitOptions::from_config(config, 0);
}

FitInput input_of(const Scenario& s) {
  FitInput in;
  in.model = &standin();
  in.cameras = s.cameras;
  in.targets = s.targets;
  in.init = s.init;
  return in;
}

TEST(Fit, TracesLogStepsAndFreezesViewLogitsInSubstageZero) {
  const Scenario s = scenario();
  const BodyFit fit = fit_body(input_of(s), short_options(20));
  EXPECT_FALSE(fit.failure);
  EXPECT_EQ(fit.steps_done, 80);
  ASSERT_FALSE(fit.trace.empty());
  std::vector<int64_t> steps;
  for (const TraceEntry& t : fit.trace) steps.push_back(t.step);
  EXPECT_EQ(steps, (std::vector<int64_t>{0, 9, 19, 29, 39, 49, 59, 69, 79}));
  // lr = 0 in sub-stage 0: the logits stay exactly 0 (weight decay multiplies by 1 - 0), w = 0.5.
  for (const TraceEntry& t : fit.trace) {
    if (t.step >= 20) continue;
    for (double w : t.view_weights) EXPECT_EQ(w, 0.5);
  }
  bool moved = false;
  for (double w : fit.view_weights) moved |= w != 0.5;
  EXPECT_TRUE(moved);
  // The 2D energy falls as the body moves onto the targets.
  const auto torso = static_cast<std::size_t>(Term::joint2d_torso);
  EXPECT_LT(fit.trace.back().value[torso], 0.5 * fit.trace.front().value[torso]);
  // Terms off in sub-stages 0-1 are not evaluated there.
  EXPECT_TRUE(std::isnan(fit.trace.front().value[static_cast<std::size_t>(Term::angle)]));
  EXPECT_EQ(fit.vertices.size(0), standin().data().num_vertices());
  EXPECT_EQ(fit.joints.size(0), 127);
  EXPECT_EQ(fit.params.body_pose.size(1), 63);
  EXPECT_EQ(fit.view_ids.size(), s.cameras.size());
}

TEST(Fit, FixedViewWeightsAreOneAndSkipTheViewCountTerm) {
  const Scenario s = scenario();
  FitOptions options = short_options(5);
  options.learn_view_weights = false;
  const BodyFit fit = fit_body(input_of(s), options);
  for (double w : fit.view_weights) EXPECT_EQ(w, 1.0);
  for (const TraceEntry& t : fit.trace) EXPECT_TRUE(std::isnan(t.value[static_cast<std::size_t>(Term::view_count)]));
}

TEST(Fit, NonFiniteTermStopsWithItsNameAndKeepsTheLastGoodState) {
  Scenario s = scenario();
  s.targets[2].xy[1].x() = std::numeric_limits<double>::quiet_NaN();
  const BodyFit fit = fit_body(input_of(s), short_options(5));
  ASSERT_TRUE(fit.failure);
  EXPECT_EQ(*fit.failure, "term joint2d_torso is nan at step 0");
  EXPECT_EQ(fit.steps_done, 0);
  EXPECT_NEAR(fit.state.transl.x(), s.init.transl.x(), 1e-6);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(fit.state.global_orient_6d[i], s.init.global_orient_6d[i], 1e-6);
}

TEST(Fit, RejectsMalformedInput) {
  const Scenario s = scenario();
  FitInput in = input_of(s);
  in.model = nullptr;
  test::expect_error([&] { fit_body(in, short_options(1)); }, {"model"});
  in = input_of(s);
  in.cameras.pop_back();
  test::expect_error([&] { fit_body(in, short_options(1)); }, {"cameras"});
  in = input_of(s);
  in.targets.clear();
  in.cameras.clear();
  test::expect_error([&] { fit_body(in, short_options(1)); }, {"targets"});
  in = input_of(s);
  in.init.pose.resize(32);
  test::expect_error([&] { fit_body(in, short_options(1)); }, {"init.pose"});
}

}  // namespace
}  // namespace genzi::lift
