#pragma once
// A top-down 2D pose estimator: one image and one person box in, one set of keypoints in a known layout out.
// Backends: HeatmapTopDownEstimator (a heatmap network such as ViTPose, heatmap_top_down_estimator.h) and
// OnnxTopDownEstimator (DWPose / RTMW style ONNX files through OpenCV, onnx_top_down.h). This header stays
// free of torch and OpenCV.
#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/lift/keypoints.h"

namespace genzi::pose2d {

struct PoseDetection {
  std::string layout;                       // a body::keypoint_layout name
  std::vector<lift::Keypoint2d> keypoints;  // the layout's count, image pixels
  std::array<double, 4> box{};              // the person box it was given, [x0, y0, x1, y1]
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  // `image` is RGB; box_xyxy = [x0, y0, x1, y1] pixels.
  virtual PoseDetection estimate(const Image8& image, const std::array<double, 4>& box_xyxy) = 0;
  virtual std::string layout() const = 0;
  // What it is, for logs and run manifests (backend, model, input size, layout, ...).
  virtual nlohmann::json describe() const = 0;
};

// A detection as one view's keypoints (lift/keypoints.h). Scores are the raw heatmap or SimCC maxima, which can
// be negative where a network sees nothing; a keypoint file's scores are confidences, so those become 0.
lift::ViewKeypoints view_keypoints(const PoseDetection& detection, int view);

// The layout with that many keypoints: 17 coco17, 26 halpe26, 68 halpe68, 133 coco_wholebody133
// (body/keypoint_tables.h). Throws genzi::Error for any other count; `what` names the model in the message.
std::string layout_for_keypoint_count(int num_keypoints, const std::string& what);

}  // namespace genzi::pose2d
