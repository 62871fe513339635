#include "genzi/eval/pose_error.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <string>

#include "genzi/core/error.h"

namespace genzi::eval {
namespace {

void require_comparable(const Joints& estimate, const Joints& truth, Eigen::Index min_rows) {
  require(estimate.rows() == truth.rows(), "joint sets differ in size",
          {.field = "estimate", .value = std::to_string(estimate.rows()) + " joints",
           .expected = std::to_string(truth.rows()) + " joints, as in the ground truth"});
  require(truth.rows() >= min_rows, "too few joints for the error",
          {.field = "truth", .value = std::to_string(truth.rows()) + " joints",
           .expected = ">= " + std::to_string(min_rows) + " joints"});
  require(estimate.allFinite(), "estimated joints are not finite", {.field = "estimate", .expected = "finite"});
  require(truth.allFinite(), "ground-truth joints are not finite", {.field = "truth", .expected = "finite"});
}

double mean_distance(const Joints& a, const Joints& b) { return (a - b).rowwise().norm().mean(); }

}  // namespace

double mpjpe(const Joints& estimate, const Joints& truth) {
  require_comparable(estimate, truth, 1);
  return mean_distance(estimate, truth);
}

double pa_mpjpe(const Joints& estimate, const Joints& truth) {
  require_comparable(estimate, truth, 3);
  // Collinear (or coincident) joints leave the rotation about their line undetermined: the centred estimate's
  // second singular value is then zero relative to the first.
  const Joints centred = estimate.rowwise() - estimate.colwise().mean();
  const Eigen::Vector3d singular = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  require(singular(0) > 0.0 && singular(1) > 1e-9 * singular(0),
          "PA-MPJPE needs joints that are not all collinear",
          {.field = "estimate", .value = "collinear joints", .expected = "joints spanning a plane"});

  // Eigen::umeyama takes points as columns and returns the 4x4 similarity mapping src onto dst, det(R) = +1.
  const Eigen::Matrix3Xd src = estimate.transpose();
  const Eigen::Matrix3Xd dst = truth.transpose();
  const Eigen::Matrix4d similarity = Eigen::umeyama(src, dst, true);
  const Eigen::Matrix3Xd aligned =
      (similarity.topLeftCorner<3, 3>() * src).colwise() + similarity.topRightCorner<3, 1>();
  return mean_distance(aligned.transpose(), truth);
}

double root_error(const Joints& estimate, const Joints& truth, Eigen::Index root) {
  require_comparable(estimate, truth, 1);
  require(root >= 0 && root < truth.rows(), "root joint index out of range",
          {.field = "root", .value = std::to_string(root),
           .expected = "0.." + std::to_string(truth.rows() - 1)});
  return (estimate.row(root) - truth.row(root)).norm();
}

}  // namespace genzi::eval
