#include "genzi/pose2d/heatmap_top_down_estimator.h"

#include <torch/types.h>
#include <torch/utils.h>

#include "genzi/body/keypoint_tables.h"
#include "genzi/core/error.h"
#include "genzi/pose2d/person_box.h"

namespace genzi::pose2d {

HeatmapTopDownEstimator::HeatmapTopDownEstimator(HeatmapNetwork network, VitPoseProcessingConfig config,
                                                 std::string layout, std::string name)
    : network_(std::move(network)), config_(config), layout_(std::move(layout)), name_(std::move(name)) {
  require(bool(network_), "the heatmap network is empty", {.file = name_});
  body::keypoint_layout(layout_);  // throws for an unknown name
}

at::Tensor HeatmapTopDownEstimator::pixel_values(const Image8& image, const std::array<double, 4>& box_xyxy) const {
  std::vector<float> values = vitpose_pixel_values(image, xyxy_to_xywh(box_xyxy), config_);
  return torch::from_blob(values.data(), {1, 3, config_.height, config_.width}, torch::kFloat32).clone();
}

std::vector<lift::Keypoint2d> HeatmapTopDownEstimator::decode(const at::Tensor& heatmaps,
                                                              const std::array<double, 4>& box_xyxy) const {
  const bool shaped = (heatmaps.dim() == 4 && heatmaps.size(0) == 1) || heatmaps.dim() == 3;
  require(shaped, "expected heatmaps [1, K, h, w]",
          {.file = name_, .field = "heatmaps", .value = c10::str(heatmaps.sizes()), .expected = "[1, K, h, w]"});
  const at::Tensor maps = heatmaps.detach().to(torch::kCPU, torch::kFloat32).reshape({-1, heatmaps.size(-2), heatmaps.size(-1)}).contiguous();
  const auto count = int(body::keypoint_layout(layout_).keypoints.size());
  require(maps.size(0) == count, "the network's keypoint count does not match the declared layout",
          {.file = name_, .field = "heatmaps", .value = std::to_string(maps.size(0)),
           .expected = std::to_string(count) + " (" + layout_ + ")"});
  const float* data = maps.data_ptr<float>();
  std::vector<float> values(data, data + maps.numel());
  // post_process_pose_estimation derives the box from the processor's size with its default factors.
  const CenterScale box = box_to_center_and_scale(xyxy_to_xywh(box_xyxy), config_.width, config_.height);
  return vitpose_decode_heatmaps(values, count, int(maps.size(1)), int(maps.size(2)), box, config_.kernel_size);
}

PoseDetection HeatmapTopDownEstimator::estimate(const Image8& image, const std::array<double, 4>& box_xyxy) {
  require(box_xyxy[2] > box_xyxy[0] && box_xyxy[3] > box_xyxy[1], "the person box is empty",
          {.file = name_, .field = "box", .value = c10::str(box_xyxy[0], ",", box_xyxy[1], ",", box_xyxy[2], ",", box_xyxy[3])});
  at::Tensor heatmaps;
  {
    torch::NoGradGuard no_grad;
    heatmaps = network_(pixel_values(image, box_xyxy));
  }
  return {layout_, decode(heatmaps, box_xyxy), box_xyxy};
}

nlohmann::json HeatmapTopDownEstimator::describe() const {
  return {{"backend", "heatmap_top_down"},
          {"model", name_},
          {"layout", layout_},
          {"input", {{"width", config_.width}, {"height", config_.height}}},
          {"image_mean", config_.image_mean},
          {"image_std", config_.image_std},
          {"decode", "argmax + DARK (gaussian kernel " + std::to_string(config_.kernel_size) + ", sigma 0.8)"}};
}

}  // namespace genzi::pose2d
