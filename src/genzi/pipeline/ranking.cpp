#include "genzi/pipeline/ranking.h"

#include "genzi/core/error.h"

namespace genzi::pipeline {

double fit_error_2d(std::span<const Eigen::Vector3d> joints, std::span<const geometry::Camera> cameras,
                    std::span<const lift::ViewTargets> targets, std::span<const double> view_weights, double score_thresh) {
  require(cameras.size() == targets.size() && targets.size() == view_weights.size(),
          "cameras, targets and view weights differ in number", {.field = "fit_error_2d"});
  const std::array<int64_t, lift::kNumFitTargets> joint_ids = lift::fit_target_joints();
  double weighted = 0, weight_sum = 0;
  for (std::size_t v = 0; v < targets.size(); ++v) {
    double sum = 0;
    int count = 0;
    for (int k = 0; k < lift::kNumFitTargets; ++k) {
      if (targets[v].score[std::size_t(k)] < score_thresh) continue;
      const Eigen::Vector2d pixel = cameras[v].project(joints[std::size_t(joint_ids[std::size_t(k)])]);
      sum += (pixel / double(cameras[v].width) - targets[v].xy[std::size_t(k)]).norm();
      ++count;
    }
    if (count == 0) continue;
    weighted += view_weights[v] * sum / count;
    weight_sum += view_weights[v];
  }
  // No usable view explains nothing: the worst error a view can plausibly have (the image diagonal).
  return weight_sum > 0 ? weighted / weight_sum : 1.5;
}

double fit_rank_score(double fit_error_2d, double non_collision, double contact) {
  return -(fit_error_2d + (1.0 - non_collision) + 0.1 * (1.0 - contact));
}

}  // namespace genzi::pipeline
