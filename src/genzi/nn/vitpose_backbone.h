#pragma once
// The ViT backbone of transformers 4.48 VitPoseBackbone: a patch convolution padded by 2 pixels, position
// embeddings whose first (class token) row is added to every patch (there is no class token), pre-LN layers
// with ViT-style attention, and the final layernorm on the stage the pose head reads. ViTPose+ checkpoints
// (num_experts > 1) replace the tail of each MLP's output by the expert of the image's dataset.
#include <ATen/ATen.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "genzi/nn/layers.h"
#include "genzi/nn/vitpose_config.h"
#include "genzi/nn/weights.h"

namespace genzi::nn {

// fc1 -> act -> fc2; with experts, fc2 gives the first hidden_size - part_features channels and the chosen
// expert the last part_features.
struct VitPoseMlp {
  Linear fc1, fc2;
  std::vector<Linear> experts;  // empty for plain ViTPose
  Activation activation = Activation::gelu;
  at::Tensor operator()(const at::Tensor& x, std::int64_t expert) const;
};

struct VitPoseBackboneLayer {
  LayerNorm layernorm_before, layernorm_after;
  Linear query, key, value, output;  // attention.attention.{query,key,value}, attention.output.dense
  VitPoseMlp mlp;
  std::int64_t heads = 1;
  // x: [N, patches, D].
  at::Tensor operator()(const at::Tensor& x, std::int64_t expert) const;
};

class VitPoseBackbone {
 public:
  VitPoseBackbone() = default;
  VitPoseBackbone(VitPoseBackboneConfig config, at::Tensor patch_weight, at::Tensor patch_bias,
                  at::Tensor position_embeddings, std::vector<VitPoseBackboneLayer> layers, LayerNorm layernorm);

  const VitPoseBackboneConfig& config() const { return config_; }
  // The expert a dataset index selects; throws genzi::Error for a mixture-of-experts model without an index
  // or with one out of range. Plain models ignore the index (as transformers does) and use 0.
  std::int64_t expert_for(std::optional<std::int64_t> dataset_index) const;
  // pixel_values: [N, num_channels, image_height, image_width] -> the layer-normed output stage as a feature
  // map [N, hidden_size, grid_height, grid_width].
  at::Tensor feature_map(const at::Tensor& pixel_values, std::optional<std::int64_t> dataset_index) const;

 private:
  VitPoseBackboneConfig config_;
  at::Tensor patch_weight_;          // [D, C, patch_height, patch_width]
  at::Tensor patch_bias_;            // [D]
  at::Tensor position_embeddings_;   // [1, patches + 1, D]
  std::vector<VitPoseBackboneLayer> layers_;
  LayerNorm layernorm_;
};

// The tensors under `prefix` ("backbone." in a VitPoseForPoseEstimation checkpoint).
VitPoseBackbone load_vitpose_backbone(Weights& weights, const std::string& prefix, const VitPoseBackboneConfig& config);

}  // namespace genzi::nn
