#pragma once
// Robust multi-view triangulation of the fitting targets, for genzi's fit start (fit_setup.h, lift.init:
// triangulated). Up to 30 % of the views of a hypothesis can show another pose, a mirrored or a shifted person,
// so each target is triangulated by MSAC over view pairs: every pair's closest point of the two rays is scored
// by the truncated squared reprojection error in all views that detected the target, and the best one is
// refined by least squares over its inlier rays (twice, re-selecting the inliers).

#include <Eigen/Core>

#include <array>
#include <optional>
#include <vector>

#include "genzi/geometry/camera.h"
#include "genzi/lift/keypoints.h"

namespace genzi::lift {

struct TriangulationOptions {
  double score_thresh = 0.25;     // a target is used in the views where its score is at least this
  double inlier_error = 0.05;     // reprojection error (of the image width) under which a view agrees
  int min_inlier_views = 3;       // fewer agreeing views: the target is not triangulated
};

struct TriangulatedTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world
  int inlier_views = 0;
  double mean_error = 0;  // mean reprojection error over the inliers, of the image width
};

// One entry per fitting target (kNumFitTargets, keypoints.h order); empty where too few views agree.
// `cameras` and `targets` are parallel (one per accepted view).
std::array<std::optional<TriangulatedTarget>, kNumFitTargets> triangulate_targets(
    const std::vector<geometry::Camera>& cameras, const std::vector<ViewTargets>& targets,
    const TriangulationOptions& options = {});

}  // namespace genzi::lift
