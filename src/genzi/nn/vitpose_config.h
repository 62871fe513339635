#pragma once
// The configs of transformers 4.48 VitPoseForPoseEstimation (config.json, model_type "vitpose") and of the
// ViT backbone it nests (backbone_config, model_type "vitpose_backbone"). Absent fields take transformers'
// defaults (ViTPose-B at 256×192); values genzi does not implement are errors naming the file and the field.
#include <cstdint>

#include "genzi/nn/json_config.h"
#include "genzi/nn/layers.h"

namespace genzi::nn {

struct VitPoseBackboneConfig {
  std::int64_t image_height = 256;  // image_size [height, width], or one number for both
  std::int64_t image_width = 192;
  std::int64_t patch_height = 16;  // patch_size, likewise
  std::int64_t patch_width = 16;
  std::int64_t num_channels = 3;
  std::int64_t hidden_size = 768;
  std::int64_t num_hidden_layers = 12;
  std::int64_t num_attention_heads = 12;
  double mlp_ratio = 4;
  // ViTPose+: num_experts > 1 splits each MLP's output into hidden_size - part_features shared channels and
  // part_features channels from the expert of the image's dataset.
  std::int64_t num_experts = 1;
  std::int64_t part_features = 256;
  Activation hidden_act = Activation::gelu;
  double layer_norm_eps = 1e-12;
  bool qkv_bias = true;
  // The stage the pose head reads (the last of out_features / out_indices): 0 is the patch embeddings, i the
  // output of layer i. Layers after it are loaded (they are in the checkpoint) but never change the result.
  std::int64_t output_stage = 12;

  std::int64_t intermediate_size() const { return static_cast<std::int64_t>(static_cast<double>(hidden_size) * mlp_ratio); }
  std::int64_t grid_height() const { return image_height / patch_height; }
  std::int64_t grid_width() const { return image_width / patch_width; }
  std::int64_t num_patches() const { return grid_height() * grid_width(); }
  bool mixture_of_experts() const { return num_experts > 1; }
};

struct VitPoseConfig {
  VitPoseBackboneConfig backbone;
  std::int64_t num_labels = 2;     // heatmap channels (keypoints): the size of id2label, as transformers counts it
  bool use_simple_decoder = true;  // false: the classic decoder (two deconvolutions)
  double scale_factor = 4;         // the simple decoder's bilinear upsampling
};

// Reads a backbone config (the backbone_config object of a VitPoseConfig, or a VitPoseBackbone's config.json).
VitPoseBackboneConfig vitpose_backbone_config_from_json(const JsonConfig& json);
// Reads a VitPoseForPoseEstimation config.json; errors about the backbone name "backbone_config.<field>".
VitPoseConfig vitpose_config_from_json(const JsonConfig& json);

}  // namespace genzi::nn
