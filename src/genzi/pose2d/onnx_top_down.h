#pragma once
// A top-down whole-body ONNX model as users have them (DWPose, RTMPose, RTMW exports), run through OpenCV's dnn
// module (OpenCV 4.6). Input [1, 3, H, W]: the mmpose crop of the box (mmpose_codec.h), RGB, (v - mean) / std.
// Outputs, recognised at load time by a trial run on a zero input:
//   * SimCC: two outputs [1, K, W * r] and [1, K, H * r] (x is the one named simcc_x, else the one whose
//     length is W * r, else the first), decoded by decode_simcc with r = simcc_split_ratio;
//   * heatmaps: one output [1, K, h, w], decoded by decode_heatmaps.
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "genzi/pose2d/estimator.h"
#include "genzi/pose2d/mmpose_codec.h"

namespace genzi::pose2d {

struct OnnxTopDownConfig {
  int input_width = 192;  // the graph's input size; OpenCV cannot report it, so it is stated (RTMW-l: 192x256,
  int input_height = 256; // DWPose dw-ll_ucoco_384: 288x384)
  std::array<double, 3> mean{123.675, 116.28, 103.53};  // RGB, on 0..255 values
  std::array<double, 3> std{58.395, 57.12, 57.375};
  double padding = 1.25;
  double simcc_split_ratio = 2.0;
  SimccScore simcc_score = SimccScore::kMin;
  std::string layout;  // empty: from the keypoint count (layout_for_keypoint_count)
};

// One network output as OpenCV returned it.
struct OnnxOutput {
  std::string name;
  std::vector<int> shape;
  std::vector<float> values;
};

class OnnxTopDownEstimator : public Estimator {
 public:
  // Throws genzi::Error naming the file when it is missing, OpenCV cannot read or run the graph, or its
  // outputs are neither SimCC nor heatmaps.
  OnnxTopDownEstimator(std::filesystem::path onnx_file, OnnxTopDownConfig config);
  ~OnnxTopDownEstimator() override;

  PoseDetection estimate(const Image8& image, const std::array<double, 4>& box_xyxy) override;
  std::string layout() const override { return layout_; }
  nlohmann::json describe() const override;

  // The network input for a box: 3 x H x W floats, channels first (crop, then normalisation).
  std::vector<float> input_for(const Image8& image, const TopDownCrop& crop) const;
  // The graph on a prepared input (3 x H x W floats); outputs in the graph's order.
  std::vector<OnnxOutput> run(const std::vector<float>& input) const;
  bool is_simcc() const { return simcc_; }

 private:
  struct Net;
  std::filesystem::path file_;
  OnnxTopDownConfig config_;
  std::unique_ptr<Net> net_;
  bool simcc_ = false;
  int x_output_ = 0;  // which output is simcc_x
  int num_keypoints_ = 0;
  std::string layout_;
};

}  // namespace genzi::pose2d
