// Robust triangulation of the fitting targets, and the triangulated fit start built on it.
#include "genzi/lift/triangulation.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <cmath>
#include <numbers>

#include "genzi/body/rotations.h"
#include "genzi/body/standin.h"
#include "genzi/core/config.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/lift/synthetic_observations.h"
#include "test_errors.h"

namespace genzi::lift {
namespace {

// Twelve cameras on a ring 2 m around (0, 0, 0.9), 0.5 m above it, as the view selection places them.
std::vector<geometry::Camera> ring_cameras() {
  std::vector<geometry::Camera> cameras;
  const Eigen::Vector3d centre(0, 0, 0.9);
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * std::numbers::pi * i / 12;
    geometry::Camera c;
    c.eye = centre + Eigen::Vector3d(2.0 * std::cos(a), 2.0 * std::sin(a), 0.5);
    c.look_at = centre;
    cameras.push_back(c);
  }
  return cameras;
}

FitJoints points_around_centre() {
  FitJoints points{};
  for (int k = 0; k < kNumFitTargets; ++k)
    points[std::size_t(k)] = Eigen::Vector3d(0.03 * k - 0.2, 0.25 * std::sin(k), 0.5 + 0.06 * k);
  return points;
}

std::vector<ViewTargets> exact_targets(const std::vector<geometry::Camera>& cameras, const FitJoints& points) {
  std::vector<ViewTargets> targets;
  for (std::size_t v = 0; v < cameras.size(); ++v) {
    ViewTargets t;
    t.view = int(v);
    for (int k = 0; k < kNumFitTargets; ++k) {
      t.xy[std::size_t(k)] = cameras[v].project(points[std::size_t(k)]) / double(cameras[v].width);
      t.score[std::size_t(k)] = 0.9;
    }
    targets.push_back(t);
  }
  return targets;
}

void expect_every_target_at(const std::array<std::optional<TriangulatedTarget>, kNumFitTargets>& found,
                            const FitJoints& points, int inlier_views) {
  for (int k = 0; k < kNumFitTargets; ++k) {
    ASSERT_TRUE(found[std::size_t(k)]) << k;
    EXPECT_LT((found[std::size_t(k)]->position - points[std::size_t(k)]).norm(), 1e-9) << k;
    EXPECT_EQ(found[std::size_t(k)]->inlier_views, inlier_views) << k;
  }
}

TEST(Triangulation, ExactViewsGiveThePoints) {
  const auto cameras = ring_cameras();
  const FitJoints points = points_around_centre();
  expect_every_target_at(triangulate_targets(cameras, exact_targets(cameras, points)), points, 12);
}

TEST(Triangulation, OutlierViewsAreOutvoted) {
  const auto cameras = ring_cameras();
  const FitJoints points = points_around_centre();
  std::vector<ViewTargets> targets = exact_targets(cameras, points);
  // Four of twelve views (a third) show the person shifted by a fifth of the image, each in its own direction.
  for (int v : {1, 4, 7, 10})
    for (Eigen::Vector2d& xy : targets[std::size_t(v)].xy) xy += 0.2 * Eigen::Vector2d(std::cos(v), std::sin(v));
  expect_every_target_at(triangulate_targets(cameras, targets), points, 8);
}

TEST(Triangulation, TargetsSeenConfidentlyInTooFewViewsAreLeftOut) {
  const auto cameras = ring_cameras();
  std::vector<ViewTargets> targets = exact_targets(cameras, points_around_centre());
  for (std::size_t v = 2; v < targets.size(); ++v) targets[v].score[3] = 0.1;  // under score_thresh
  for (std::size_t v = 3; v < targets.size(); ++v) targets[v].score[5] = 0.1;
  const auto found = triangulate_targets(cameras, targets);
  EXPECT_FALSE(found[3]);  // two views
  ASSERT_TRUE(found[5]);   // three views
  EXPECT_EQ(found[5]->inlier_views, 3);
  EXPECT_TRUE(found[4]);
}

const body::BodyModel& standin() {
  static const body::BodyModel model(body::model_data_from_npz(body::make_standin_model(), "stand-in"),
                                     body::BodyModelOptions{.num_pca_comps = 12});
  return model;
}

TEST(TriangulatedStart, RecoversTheTorsoPlacementOfTheViews) {
  const auto cameras = ring_cameras();
  // The stand-in in its rest pose, stood up in the z-up world (its +y to +z), turned 130 degrees about +z and
  // moved: what the triangulated start must find.
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(2.27, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d transl(0.15, -0.1, 0.05);
  torch::NoGradGuard no_grad;
  body::BodyParams truth;
  const Eigen::AngleAxisd axis_angle(rotation);
  const Eigen::Vector3d rotvec = axis_angle.angle() * axis_angle.axis();
  truth.global_orient = torch::tensor({rotvec.x(), rotvec.y(), rotvec.z()}).reshape({1, 3}).to(torch::kFloat);
  truth.transl = torch::tensor({transl.x(), transl.y(), transl.z()}).reshape({1, 3}).to(torch::kFloat);
  const at::Tensor joints = standin().forward(truth).joints[0].to(torch::kDouble);
  FitJoints points{};
  const auto target_joints = fit_target_joints();
  for (int k = 0; k < kNumFitTargets; ++k) {
    const at::Tensor p = joints[target_joints[std::size_t(k)]];
    points[std::size_t(k)] = {p[0].item<double>(), p[1].item<double>(), p[2].item<double>()};
  }
  const std::vector<ViewTargets> targets = exact_targets(cameras, points);
  const Eigen::Vector3d mean_eye(0, 0, 1.4), point(0, 0, 0.9);

  Config config = Config::defaults();
  ASSERT_EQ(config.text("lift.init"), "triangulated");
  const FitStart start = fit_start(standin(), config, mean_eye, point, cameras, targets, body::PoseSpace::axis_angle);
  EXPECT_EQ(start.method, "triangulated") << start.detail;
  EXPECT_LT((start.state.transl - transl).norm(), 1e-4);
  const auto& r6 = start.state.global_orient_6d;
  const at::Tensor found = body::rotation_6d_to_matrix(torch::tensor({r6[0], r6[1], r6[2], r6[3], r6[4], r6[5]},
                                                                     torch::kDouble).reshape({1, 6}))[0];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(found[i][j].item<double>(), rotation(i, j), 1e-4) << i << j;

  // Too few confident torso targets, a pelvis far from the point, or lift.init: reference give the reference's.
  const FitState reference = reference_start(mean_eye, point, config, body::PoseSpace::axis_angle, 10);
  std::vector<ViewTargets> unsure = targets;
  for (ViewTargets& t : unsure)
    for (int k = 0; k < 4; ++k) t.score[std::size_t(k)] = 0.1;
  const FitStart few = fit_start(standin(), config, mean_eye, point, cameras, unsure, body::PoseSpace::axis_angle);
  EXPECT_EQ(few.method, "reference");
  EXPECT_NE(few.detail.find("2 of the 6 torso targets"), std::string::npos) << few.detail;
  EXPECT_EQ(few.state.transl, reference.transl);
  // Pelvis and hips alone lie on about one line: no rotation can be read from them.
  std::vector<ViewTargets> lower_only = targets;
  for (ViewTargets& t : lower_only)
    for (int k = 3; k < 6; ++k) t.score[std::size_t(k)] = 0.1;
  const FitStart lower = fit_start(standin(), config, mean_eye, point, cameras, lower_only, body::PoseSpace::axis_angle);
  EXPECT_EQ(lower.method, "reference");
  EXPECT_NE(lower.detail.find("3 of pelvis and hips, 0 of neck and shoulders"), std::string::npos) << lower.detail;
  // Points of both groups, but on one line (a detector that put them all on the spine).
  FitJoints line = points_around_centre();
  for (int k : {0, 3, 4}) line[std::size_t(k)] = Eigen::Vector3d(0.05, -0.02, 0.4 + 0.2 * k);
  std::vector<ViewTargets> on_a_line = exact_targets(cameras, line);
  for (ViewTargets& t : on_a_line)
    for (int k : {1, 2, 5}) t.score[std::size_t(k)] = 0.1;
  const FitStart collinear = fit_start(standin(), config, mean_eye, point, cameras, on_a_line, body::PoseSpace::axis_angle);
  EXPECT_EQ(collinear.method, "reference");
  EXPECT_NE(collinear.detail.find("nearly on one line"), std::string::npos) << collinear.detail;
  const FitStart far = fit_start(standin(), config, mean_eye, Eigen::Vector3d(3, 0, 0.9), cameras, targets,
                                 body::PoseSpace::axis_angle);
  EXPECT_EQ(far.method, "reference");
  config.set("lift.init", "reference");
  EXPECT_EQ(fit_start(standin(), config, mean_eye, point, cameras, targets, body::PoseSpace::axis_angle).method,
            "reference");
  config.set("lift.init", "midway");
  test::expect_error([&] { fit_start(standin(), config, mean_eye, point, cameras, targets, body::PoseSpace::axis_angle); },
                     {"lift.init", "midway", "triangulated or reference"});
}

}  // namespace
}  // namespace genzi::lift
