#pragma once
// The CLIP vision tower at parity with transformers 4.31 CLIPVisionTransformer: a bias-free patch convolution,
// the class embedding prepended, position embeddings added, pre_layrnorm (transformers' spelling, which the
// checkpoints keep), pre-LN encoder layers without a mask, and post_layernorm on the class token as the pooled
// output.
#include <ATen/ATen.h>

#include <cstdint>
#include <string>

#include "genzi/nn/clip_encoder.h"
#include "genzi/nn/json_config.h"

namespace genzi::nn {

// transformers 4.31 CLIPVisionConfig; absent fields take its defaults (ViT-B/32 at 224²).
struct ClipVisionConfig : ClipEncoderShape {
  ClipVisionConfig() : ClipEncoderShape{768, 3072, 12, 12, Activation::quick_gelu, 1e-5} {}
  std::int64_t projection_dim = 512;  // used by CLIPVisionModelWithProjection only
  std::int64_t num_channels = 3;
  std::int64_t image_size = 224;
  std::int64_t patch_size = 32;

  std::int64_t num_positions() const { return (image_size / patch_size) * (image_size / patch_size) + 1; }
};

ClipVisionConfig clip_vision_config_from_json(const JsonConfig& json);

struct ClipVisionOutput {
  at::Tensor last_hidden_state;  // [B, 1 + patches, D], before post_layernorm (as transformers returns it)
  at::Tensor pooler_output;      // [B, D]: post_layernorm(class token)
};

class ClipVisionModel {
 public:
  ClipVisionModel() = default;
  ClipVisionModel(ClipVisionConfig config, Conv2d patch_embedding, at::Tensor class_embedding,
                  at::Tensor position_embedding, LayerNorm pre_layrnorm, ClipEncoder encoder, LayerNorm post_layernorm);

  const ClipVisionConfig& config() const { return config_; }
  // pixel_values: [B, num_channels, image_size, image_size] in the model's dtype and device (see
  // clip_image_processor.h). Throws genzi::Error for another shape.
  ClipVisionOutput forward(const at::Tensor& pixel_values) const;

 private:
  ClipVisionConfig config_;
  Conv2d patch_embedding_;
  at::Tensor class_embedding_;     // [D]
  at::Tensor position_embedding_;  // [positions, D]
  LayerNorm pre_layrnorm_;
  ClipEncoder encoder_;
  LayerNorm post_layernorm_;
};

// The tensors under `prefix` ("vision_model." for CLIPModel and CLIPVisionModel checkpoints).
ClipVisionModel load_clip_vision_transformer(Weights& weights, const std::string& prefix,
                                             const ClipVisionConfig& config);

}  // namespace genzi::nn
