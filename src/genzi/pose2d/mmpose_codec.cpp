#include "genzi/pose2d/mmpose_codec.h"

#include <algorithm>
#include <string>

#include "genzi/core/error.h"

namespace genzi::pose2d {

TopDownCrop mmpose_top_down_crop(const std::array<double, 4>& box_xyxy, int input_width, int input_height,
                                 double padding) {
  require(input_width > 0 && input_height > 0, "the network input size must be positive");
  TopDownCrop crop;
  crop.input_width = input_width;
  crop.input_height = input_height;
  crop.center = {(box_xyxy[0] + box_xyxy[2]) * 0.5, (box_xyxy[1] + box_xyxy[3]) * 0.5};
  double w = (box_xyxy[2] - box_xyxy[0]) * padding, h = (box_xyxy[3] - box_xyxy[1]) * padding;
  require(w > 0 && h > 0, "the person box is empty",
          {.field = "box", .value = std::to_string(box_xyxy[0]) + "," + std::to_string(box_xyxy[1]) + "," +
                                    std::to_string(box_xyxy[2]) + "," + std::to_string(box_xyxy[3])});
  const double aspect = double(input_width) / input_height;
  if (w > h * aspect) {
    h = w / aspect;
  } else {
    w = h * aspect;
  }
  crop.size = {w, h};
  const double s = input_width / w;
  crop.matrix = {s, 0.0, input_width * 0.5 - crop.center[0] * s, 0.0, s, input_height * 0.5 - crop.center[1] * s};
  return crop;
}

lift::Keypoint2d crop_to_image(const TopDownCrop& crop, double u, double v, double score) {
  return {u / crop.input_width * crop.size[0] + crop.center[0] - crop.size[0] * 0.5,
          v / crop.input_height * crop.size[1] + crop.center[1] - crop.size[1] * 0.5, score};
}

SimccScore parse_simcc_score(const std::string& text, const std::string& field) {
  if (text == "min") return SimccScore::kMin;
  require(text == "mean", "unknown SimCC score rule",
          {.field = field, .value = text, .expected = "min (mmpose) or mean (rtmlib / DWPose ports)"});
  return SimccScore::kMean;
}

std::string simcc_score_name(SimccScore score) { return score == SimccScore::kMin ? "min" : "mean"; }

std::vector<lift::Keypoint2d> decode_simcc(const std::vector<float>& simcc_x, const std::vector<float>& simcc_y,
                                           int num_keypoints, double split_ratio, SimccScore score,
                                           const TopDownCrop& crop) {
  require(num_keypoints > 0 && simcc_x.size() % num_keypoints == 0 && simcc_y.size() % num_keypoints == 0 &&
              !simcc_x.empty() && !simcc_y.empty(),
          "SimCC outputs do not split into the keypoint count",
          {.field = "simcc", .value = std::to_string(simcc_x.size()) + " and " + std::to_string(simcc_y.size()) + " values",
           .expected = "multiples of " + std::to_string(num_keypoints)});
  require(split_ratio > 0, "the SimCC split ratio must be positive", {.field = "simcc_split_ratio"});
  const std::size_t lx = simcc_x.size() / num_keypoints, ly = simcc_y.size() / num_keypoints;
  std::vector<lift::Keypoint2d> keypoints(num_keypoints);
  for (int k = 0; k < num_keypoints; ++k) {
    const float* x = simcc_x.data() + k * lx;
    const float* y = simcc_y.data() + k * ly;
    const auto ix = std::max_element(x, x + lx), iy = std::max_element(y, y + ly);
    const float value = score == SimccScore::kMin ? std::min(*ix, *iy) : 0.5f * (*ix + *iy);
    double u = double(ix - x), v = double(iy - y);
    if (value <= 0.0f) u = v = -1.0;
    keypoints[k] = crop_to_image(crop, u / split_ratio, v / split_ratio, value);
  }
  return keypoints;
}

std::vector<lift::Keypoint2d> decode_heatmaps(const std::vector<float>& heatmaps, int num_keypoints, int height,
                                              int width, const TopDownCrop& crop) {
  const std::size_t plane = std::size_t(height) * width;
  require(num_keypoints > 0 && height > 0 && width > 0 && heatmaps.size() == plane * num_keypoints,
          "heatmaps do not have the stated shape", {.field = "heatmaps", .value = std::to_string(heatmaps.size()) + " values"});
  std::vector<lift::Keypoint2d> keypoints(num_keypoints);
  for (int k = 0; k < num_keypoints; ++k) {
    const float* map = heatmaps.data() + k * plane;
    const auto best = std::size_t(std::max_element(map, map + plane) - map);
    const float value = map[best];
    double u = -1.0, v = -1.0;
    if (value > 0.0f) {
      const int x = int(best % width), y = int(best / width);
      u = x;
      v = y;
      auto at = [&](int xx, int yy) { return map[std::size_t(yy) * width + xx]; };
      const float dx = (1 < x && x < width - 1 && 0 < y && y < height) ? at(x + 1, y) - at(x - 1, y) : 0.0f;
      const float dy = (1 < y && y < height - 1 && 0 < x && x < width) ? at(x, y + 1) - at(x, y - 1) : 0.0f;
      u += 0.25 * ((dx > 0) - (dx < 0));
      v += 0.25 * ((dy > 0) - (dy < 0));
    }
    // -1 stays -1 in heatmap units, as mmpose scales it with the rest.
    u *= double(crop.input_width) / width;
    v *= double(crop.input_height) / height;
    keypoints[k] = crop_to_image(crop, u, v, value);
  }
  return keypoints;
}

}  // namespace genzi::pose2d
