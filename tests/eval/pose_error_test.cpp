#include "genzi/eval/pose_error.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <random>

#include "genzi/core/error.h"

namespace genzi::eval {
namespace {

Joints random_joints(int n, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 0.4);
  Joints joints(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) joints(i, c) = normal(rng);
  return joints;
}

TEST(PoseError, MpjpeIsTheMeanJointDistance) {
  Joints truth(2, 3);
  truth << 0, 0, 0, 1, 0, 0;
  Joints estimate(2, 3);
  estimate << 3, 4, 0, 1, 0, 1;  // errors 5 and 1
  EXPECT_DOUBLE_EQ(mpjpe(estimate, truth), 3.0);
  EXPECT_DOUBLE_EQ(root_error(estimate, truth), 5.0);
  EXPECT_DOUBLE_EQ(root_error(estimate, truth, 1), 1.0);
}

TEST(PoseError, PaMpjpeIgnoresASimilarityTransformButMpjpeDoesNot) {
  std::mt19937 rng(7);
  const Joints truth = random_joints(22, rng);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::RowVector3d shift(0.4, -1.2, 2.0);
  const Joints estimate = (1.7 * truth * rotation.transpose()).rowwise() + shift;

  EXPECT_NEAR(pa_mpjpe(estimate, truth), 0.0, 1e-9);
  EXPECT_GT(mpjpe(estimate, truth), 0.5);
}

TEST(PoseError, PaMpjpeDoesNotUseAReflection) {
  // A mirrored skeleton cannot be aligned by a proper rotation, so its error stays clearly above zero.
  std::mt19937 rng(11);
  const Joints truth = random_joints(15, rng);
  Joints mirrored = truth;
  mirrored.col(0) *= -1.0;
  EXPECT_GT(pa_mpjpe(mirrored, truth), 0.05);
}

TEST(PoseError, PaMpjpeOfNoisyJointsIsBelowMpjpe) {
  std::mt19937 rng(3);
  const Joints truth = random_joints(22, rng);
  const Joints noise = random_joints(22, rng) * 0.05;
  const Joints estimate = (truth + noise).rowwise() + Eigen::RowVector3d(0.3, 0.0, 0.0);
  const double aligned = pa_mpjpe(estimate, truth);
  EXPECT_GT(aligned, 0.0);
  EXPECT_LT(aligned, mpjpe(estimate, truth));
  // The aligned error can be no worse than the noise alone (identity scale and rotation are candidates).
  EXPECT_LE(aligned, mpjpe(truth + noise, truth) + 1e-12);
}

TEST(PoseError, RejectsBadInput) {
  Joints three(3, 3);
  three << 0, 0, 0, 1, 0, 0, 2, 0, 0;  // collinear
  Joints two(2, 3);
  two.setZero();
  EXPECT_THROW(mpjpe(three, two), genzi::Error);
  EXPECT_THROW(pa_mpjpe(three, three), genzi::Error);
  EXPECT_THROW(pa_mpjpe(two, two), genzi::Error);
  EXPECT_THROW(root_error(three, three, 3), genzi::Error);
  Joints nan = three;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(mpjpe(nan, three), genzi::Error);
}

}  // namespace
}  // namespace genzi::eval
