#include "genzi/pipeline/ranking.h"

#include <gtest/gtest.h>

#include <vector>

namespace genzi::pipeline {
namespace {

geometry::Camera front_camera() {
  geometry::Camera camera;
  camera.eye = {0, -3, 1};
  camera.look_at = {0, 0, 1};
  camera.up = {0, 0, 1};
  camera.width = camera.height = 100;
  return camera;
}

TEST(Ranking, FitErrorIsTheWeightedMeanTargetDistanceOverDetectedTargets) {
  const geometry::Camera camera = front_camera();
  std::vector<Eigen::Vector3d> joints(127, Eigen::Vector3d(0, 0, 1));
  lift::ViewTargets exact, shifted;
  for (int k = 0; k < lift::kNumFitTargets; ++k) {
    const Eigen::Vector2d xy = camera.project(joints[0]) / 100.0;
    exact.xy[std::size_t(k)] = xy;
    exact.score[std::size_t(k)] = 0.9;
    shifted.xy[std::size_t(k)] = xy + Eigen::Vector2d(0.1, 0);
    shifted.score[std::size_t(k)] = 0.9;
  }
  shifted.score[0] = 0.1;  // below the threshold: not counted
  shifted.xy[0] += Eigen::Vector2d(5, 5);
  const std::vector<geometry::Camera> cameras{camera, camera};
  const std::vector<lift::ViewTargets> targets{exact, shifted};
  EXPECT_NEAR(fit_error_2d(joints, cameras, targets, std::vector<double>{1, 1}, 0.25), 0.05, 1e-9);
  EXPECT_NEAR(fit_error_2d(joints, cameras, targets, std::vector<double>{1, 3}, 0.25), 0.075, 1e-9);
}

TEST(Ranking, CollisionsAndMissingContactLowerTheScore) {
  EXPECT_GT(fit_rank_score(0.02, 1.0, 1.0), fit_rank_score(0.02, 0.95, 1.0));
  EXPECT_GT(fit_rank_score(0.02, 1.0, 1.0), fit_rank_score(0.02, 1.0, 0.0));
  EXPECT_GT(fit_rank_score(0.02, 1.0, 1.0), fit_rank_score(0.05, 1.0, 1.0));
  EXPECT_DOUBLE_EQ(fit_rank_score(0.0, 1.0, 1.0), 0.0);
}

}  // namespace
}  // namespace genzi::pipeline
