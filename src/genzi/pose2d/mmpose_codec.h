#pragma once
// mmpose's (1.x) top-down box crop and its SimCC and heatmap decoders, as DWPose / RTMPose / RTMW ONNX users
// run them. Torch-free; the warp itself is OpenCV's (onnx_top_down.cpp).
//
// Crop (bbox_xyxy2cs + TopdownAffine, no UDP), for an input of W x H and a box [x0, y0, x1, y1]:
//   center = ((x0 + x1) / 2, (y0 + y1) / 2);  (w, h) = (x1 - x0, y1 - y0) * padding (1.25);
//   aspect fix to W / H: if w > h * W / H then h = w * H / W, else w = h * W / H (widened, never cut);
//   image -> input: u = (x - cx) * W / w + W / 2,  v = (y - cy) * W / w + H / 2  (one scale from the widths,
//   as mmpose's three-point get_warp_matrix), warped with cv::warpAffine, bilinear, border 0.
// Back to the image: x = u / W * w + cx - w / 2,  y = v / H * h + cy - h / 2.
#include <array>
#include <string>
#include <vector>

#include "genzi/lift/keypoints.h"

namespace genzi::pose2d {

struct TopDownCrop {
  std::array<double, 2> center{};
  std::array<double, 2> size{};    // the padded, aspect-fixed box (w, h), image pixels
  std::array<double, 6> matrix{};  // 2x3 row-major, image -> network input pixels
  int input_width = 0, input_height = 0;
};
TopDownCrop mmpose_top_down_crop(const std::array<double, 4>& box_xyxy, int input_width, int input_height,
                                 double padding = 1.25);

// Network-input pixels -> image pixels (mmpose's keypoints / input_size * scale + center - scale / 2).
lift::Keypoint2d crop_to_image(const TopDownCrop& crop, double u, double v, double score);

// How SimCC turns the two 1D maxima into one score: mmpose's get_simcc_maximum takes the smaller one
// (kMin); rtmlib and some DWPose ports take their mean (kMean).
enum class SimccScore { kMin, kMean };
// "min" or "mean"; anything else throws genzi::Error naming `field`.
SimccScore parse_simcc_score(const std::string& text, const std::string& field);
std::string simcc_score_name(SimccScore score);

// simcc_x: K x Lx, simcc_y: K x Ly (row-major). Location = first argmax / split_ratio (input pixels); a
// keypoint whose score is <= 0 gets location (-1, -1) before the mapping back, as mmpose marks it.
std::vector<lift::Keypoint2d> decode_simcc(const std::vector<float>& simcc_x, const std::vector<float>& simcc_y,
                                           int num_keypoints, double split_ratio, SimccScore score,
                                           const TopDownCrop& crop);

// mmpose's MSRAHeatmap decode without DARK: first argmax (-1 when the maximum is <= 0), a quarter-pixel step
// towards the larger neighbour (refine_keypoints: in x when 1 < x < w - 1 and 0 < y < h, in y when
// 1 < y < h - 1 and 0 < x < w), times input_size / heatmap_size, then back to the image. Score = the maximum.
std::vector<lift::Keypoint2d> decode_heatmaps(const std::vector<float>& heatmaps, int num_keypoints, int height,
                                              int width, const TopDownCrop& crop);

}  // namespace genzi::pose2d
