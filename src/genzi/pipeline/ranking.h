#pragma once
// How fits are ranked. The reference ranks stage-0 fits by CLIP score (spec §1.2 step 4). Without a CLIP model
// (template mode, or no model given) genzi ranks by a documented fallback, "fit":
//
//   score = -(fit_error_2d + (1 - non_collision) + 0.1 * (1 - contact))
//
// where fit_error_2d is the view-weighted mean, over the fit's accepted views, of the mean distance between the
// projected fitting joints and their detected targets (targets with score >= keypoints.score_thresh), in units of
// the image size; non_collision and contact are the physical metrics of §8.3 (contact 0 or 1). A fit that
// explains its views badly or goes through the scene ranks low. Higher is better.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "genzi/geometry/camera.h"
#include "genzi/lift/keypoints.h"

namespace genzi::pipeline {

inline constexpr const char* kFitRanking = "fit";
inline constexpr const char* kFitRankingFormula = "-(fit_error_2d + (1 - non_collision) + 0.1 * (1 - contact))";

// joints: the 127 fitted joints (world); one camera, target set and weight per accepted view.
double fit_error_2d(std::span<const Eigen::Vector3d> joints, std::span<const geometry::Camera> cameras,
                    std::span<const lift::ViewTargets> targets, std::span<const double> view_weights, double score_thresh);

double fit_rank_score(double fit_error_2d, double non_collision, double contact);

}  // namespace genzi::pipeline
