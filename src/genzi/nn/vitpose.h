#pragma once
// transformers 4.48 VitPoseForPoseEstimation: the ViT backbone (vitpose_backbone.h), its output stage as a
// feature map at 1/patch resolution, and one of two heads turning it into per-keypoint heatmaps:
//   simple:  ReLU, bilinear upsampling by scale_factor (align_corners false), 3×3 conv (head.conv)
//   classic: two (4×4, stride 2) deconvolutions, each with BatchNorm (inference statistics) and ReLU, then
//            a 1×1 conv (head.deconv1, head.batchnorm1, head.deconv2, head.batchnorm2, head.conv)
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <variant>

#include "genzi/nn/layers.h"
#include "genzi/nn/vitpose_backbone.h"
#include "genzi/nn/vitpose_config.h"

namespace genzi::nn {

struct VitPoseSimpleDecoder {
  Conv2d conv;
  double scale_factor = 4;
  at::Tensor operator()(const at::Tensor& features) const;
};

// torch's BatchNorm2d in eval mode.
struct BatchNorm2d {
  at::Tensor weight, bias, running_mean, running_var;
  double eps = 1e-5;
  at::Tensor operator()(const at::Tensor& x) const;
};

struct VitPoseClassicDecoder {
  at::Tensor deconv1, deconv2;  // ConvTranspose2d weights [in, 256, 4, 4], no bias
  BatchNorm2d batchnorm1, batchnorm2;
  Conv2d conv;
  at::Tensor operator()(const at::Tensor& features) const;
};

class VitPoseForPoseEstimation {
 public:
  using Head = std::variant<VitPoseSimpleDecoder, VitPoseClassicDecoder>;

  VitPoseForPoseEstimation(VitPoseConfig config, VitPoseBackbone backbone, Head head);

  const VitPoseConfig& config() const { return config_; }
  const VitPoseBackbone& backbone() const { return backbone_; }

  // pixel_values: [N, 3, image_height, image_width], normalised as VitPoseImageProcessor does; converted to
  // the model's dtype and device. dataset_index picks the ViTPose+ expert for every image of the batch and is
  // required there (the error says what it means); plain ViTPose ignores it.
  // Returns [N, num_labels, H, W]: H, W = 4 × the patch grid for the classic head, scale_factor × for the simple.
  at::Tensor heatmaps(const at::Tensor& pixel_values, std::optional<std::int64_t> dataset_index = std::nullopt) const;

 private:
  VitPoseConfig config_;
  VitPoseBackbone backbone_;
  Head head_;
};

// The tensors of a VitPoseForPoseEstimation checkpoint ("backbone.*", "head.*"), strictly: every shape is
// checked and nothing may be left over.
VitPoseForPoseEstimation load_vitpose_weights(Weights& weights, const VitPoseConfig& config);

// A transformers model folder (config.json + model.safetensors, or its shards). On at::kMeta only the names
// and shapes are checked.
VitPoseForPoseEstimation load_vitpose(const std::filesystem::path& dir, at::ScalarType dtype = at::kFloat,
                                      at::Device device = at::kCPU);

}  // namespace genzi::nn
