#pragma once
// The 2D pose estimator a user points genzi at (--pose PATH): a Hugging Face ViTPose / ViTPose+ folder
// (config.json with VitPoseForPoseEstimation, model.safetensors, optional preprocessor_config.json), run by
// HeatmapTopDownEstimator around nn::VitPoseForPoseEstimation; or a top-down ONNX file (DWPose / RTMW style),
// run by OnnxTopDownEstimator.
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "genzi/pose2d/estimator.h"
#include "genzi/pose2d/mmpose_codec.h"

namespace genzi::pose2d {

struct EstimatorOptions {
  at::ScalarType dtype = at::kFloat;  // ViTPose weights and compute
  at::Device device = at::kCPU;
  // ViTPose+ (mixture of experts): the expert to use; none: 0 (COCO) for a ViTPose+ model, ignored otherwise.
  std::optional<std::int64_t> dataset_index;
  int onnx_input_width = 192;   // ONNX: the graph's input size (OpenCV cannot report it)
  int onnx_input_height = 256;
  SimccScore simcc_score = SimccScore::kMin;  // ONNX SimCC models: how the x and y maxima make one score
  std::string layout;           // force a keypoint layout; empty: from the model's keypoint count
};

// Throws genzi::Error naming the path when it is neither, or when the model cannot be loaded.
std::unique_ptr<Estimator> load_estimator(const std::filesystem::path& path, const EstimatorOptions& options = {});

}  // namespace genzi::pose2d
