#pragma once
// A top-down estimator around any heatmap network with ViTPose's processing (vitpose_processing.h): crop and
// normalise the box, run the network, decode the heatmaps. The ViTPose model plugs in as the network function.
#include <ATen/Tensor.h>

#include <functional>
#include <string>

#include "genzi/pose2d/estimator.h"
#include "genzi/pose2d/vitpose_processing.h"

namespace genzi::pose2d {

// pixel_values [1, 3, H, W] float32 on the CPU -> heatmaps [1, K, h, w] (any device or floating dtype; the
// function moves the input where its weights are).
using HeatmapNetwork = std::function<at::Tensor(const at::Tensor& pixel_values)>;

class HeatmapTopDownEstimator : public Estimator {
 public:
  // `layout` names a body::keypoint_layout (layout_for_keypoint_count turns a model's keypoint count into
  // one); the heatmaps' K must be its count. `name` identifies the model in errors and describe().
  HeatmapTopDownEstimator(HeatmapNetwork network, VitPoseProcessingConfig config, std::string layout,
                          std::string name = "heatmap network");

  PoseDetection estimate(const Image8& image, const std::array<double, 4>& box_xyxy) override;
  std::string layout() const override { return layout_; }
  nlohmann::json describe() const override;

  // The network input for one box (what estimate feeds the network).
  at::Tensor pixel_values(const Image8& image, const std::array<double, 4>& box_xyxy) const;
  // Heatmaps [1, K, h, w] or [K, h, w] -> keypoints in image pixels for that box.
  std::vector<lift::Keypoint2d> decode(const at::Tensor& heatmaps, const std::array<double, 4>& box_xyxy) const;

 private:
  HeatmapNetwork network_;
  VitPoseProcessingConfig config_;
  std::string layout_;
  std::string name_;
};

}  // namespace genzi::pose2d
