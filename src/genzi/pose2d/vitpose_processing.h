#pragma once
// transformers' VitPoseImageProcessor (4.48) re-implemented: the box -> crop warp, rescale and normalisation
// that make ViTPose's pixel_values, and post_process_pose_estimation's heatmap decoding (argmax, DARK
// refinement, back to image pixels). Torch-free: tensors are plain float buffers, channels first.
//
// Numbers follow the Python code's own float32/float64 steps, so pixel_values agree to float rounding:
//   box (COCO x, y, w, h) -> center = (x + w/2, y + h/2) and scale = (w', h') / normalize_factor * 1.25 (float32),
//   where w', h' widen the box to the model aspect ratio W/H (never shrink it);
//   warp: x_out = sx * (x_in - cx + 100 * scale_x), sx = (W - 1) / (200 * scale_x), likewise y (the "unbiased"
//   matrix, float32 entries; 200 is fixed in the processor's warp whatever normalize_factor says);
//   sampling: scipy.ndimage.affine_transform(order=1, mode="constant", cval=0) on each uint8 channel — bilinear
//   inside [0, w-1] x [0, h-1], 0 outside, rounded half up to uint8 (the output keeps the input dtype);
//   value = ((u8 * rescale_factor as float32) - mean) / std in float32.
// This is not OpenCV's warpAffine: that one uses 5-bit fixed-point weights (up to 2 uint8 levels apart on about
// a fifth of the values, measured on the oracle's crops) and, within a pixel outside the edge, blends the last
// pixel with the border value where scipy gives 0 outright.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/lift/keypoints.h"

namespace genzi::pose2d {

struct VitPoseProcessingConfig {
  int width = 192;   // size.width of the network input
  int height = 256;  // size.height
  bool do_rescale = true;
  double rescale_factor = 1.0 / 255.0;
  bool do_normalize = true;
  std::array<double, 3> image_mean{0.485, 0.456, 0.406};  // ImageNet, RGB
  std::array<double, 3> image_std{0.229, 0.224, 0.225};
  double normalize_factor = 200.0;  // "pixel_std" of the box scale (preprocessing only, as in the processor)
  double padding_factor = 1.25;
  int kernel_size = 11;  // DARK blur size: post_process_pose_estimation's default (sigma is fixed at 0.8)
};

// The folder's preprocessor_config.json (fields size.{height,width}, do_rescale, rescale_factor, do_normalize,
// image_mean, image_std, normalize_factor, do_affine_transform), or the defaults above when the folder has
// none. Throws genzi::Error naming the file and field for a wrong type, or for do_affine_transform = false
// (genzi supports top-down crops only).
VitPoseProcessingConfig read_vitpose_processing_config(const std::filesystem::path& folder);

struct CenterScale {
  std::array<float, 2> center{};  // box centre, image pixels
  std::array<float, 2> scale{};   // padded, aspect-fixed box size / normalize_factor
};

// box_to_center_and_scale for a COCO box (x, y, w, h) and a network input of width x height.
CenterScale box_to_center_and_scale(const std::array<double, 4>& box_xywh, int width, int height,
                                    double normalize_factor = 200.0, double padding_factor = 1.25);

// The processor's 2x3 warp (row-major, float32 entries as get_warp_matrix stores them): image -> crop pixels.
std::array<float, 6> vitpose_warp_matrix(const CenterScale& box, int width, int height);

// The crop as scipy samples it (see the header comment). `image` has 1..4 uint8 channels.
Image8 vitpose_warp(const Image8& image, const std::array<float, 6>& matrix, int width, int height);

// pixel_values for one RGB image and box: 3 x height x width floats, channels first.
std::vector<float> vitpose_pixel_values(const Image8& image, const std::array<double, 4>& box_xywh,
                                        const VitPoseProcessingConfig& config);

// post_process_pose_estimation for one person: heatmaps are num_keypoints x height x width floats (channels
// first). Keypoints are image pixels; the score is the raw heatmap maximum. A channel without a positive value
// gets the processor's peak (-1, -1) before refinement, as it does.
std::vector<lift::Keypoint2d> vitpose_decode_heatmaps(const std::vector<float>& heatmaps, int num_keypoints,
                                                      int height, int width, const CenterScale& box,
                                                      int kernel_size = 11);

}  // namespace genzi::pose2d
