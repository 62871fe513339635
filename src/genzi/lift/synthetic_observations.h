#pragma once
// Synthetic 2D observations of a ground-truth body for the lifting benchmark: the 17 fitting joints projected
// into every view (what a perfect detector would report), then corrupted the way real detections on inpainted
// views go wrong, reproducibly from a seed (std::mt19937_64):
//   * noise: Gaussian, sigma a fraction of the image size, on every coordinate of every keypoint;
//   * dropout: a fraction of all keypoints (over all views) lose their detection: a low score and a position
//     anywhere in the image;
//   * outlier views: a fraction of the views (rounded) show something else with full confidence, which is what
//     makes them dangerous: another pose (`decoy`, e.g. another library pose in the same place), the
//     left-right swapped skeleton, or the whole skeleton shifted by 15-30% of the image.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "genzi/geometry/camera.h"
#include "genzi/lift/keypoints.h"

namespace genzi::lift {

using FitJoints = std::array<Eigen::Vector3d, kNumFitTargets>;  // world positions of fit_target_joints()

enum class OutlierKind { none, other_pose, left_right_swap, shifted };
std::string_view outlier_kind_name(OutlierKind kind);  // "none" | "other_pose" | "left_right_swap" | "shifted"

struct CorruptionOptions {
  double noise_sigma = 0.02;            // of the image size
  double dropout_fraction = 0.10;       // of all keypoints
  double outlier_view_fraction = 0.30;  // of the views, rounded to the nearest count
  double shift_min = 0.15, shift_max = 0.30;  // outlier shift length, of the image size
  double score_min = 0.80, score_max = 0.95;  // detected keypoints (outlier views included)
  double dropped_score_min = 0.05, dropped_score_max = 0.15;
  std::uint64_t seed = 1;

  static CorruptionOptions clean();  // exact projections at full confidence: no noise, dropout or outliers
};

struct SyntheticObservations {
  std::vector<ViewTargets> targets;        // one per camera, view = the camera's index
  std::vector<OutlierKind> outlier_kind;   // one per camera
  std::vector<int> outlier_views;          // indices of the views with outlier_kind != none, ascending
  int dropped_keypoints = 0;
};

// The fitting-target index of each target's left-right twin (itself for the middle joints), from the joint names.
std::array<int, kNumFitTargets> left_right_swap();

// Throws genzi::Error for no cameras, fractions outside [0, 1], a negative sigma or a shift range that is not
// ordered.
SyntheticObservations synthesize_observations(const std::vector<geometry::Camera>& cameras, const FitJoints& truth,
                                              const FitJoints& decoy, const CorruptionOptions& options);

}  // namespace genzi::lift
