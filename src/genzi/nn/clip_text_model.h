#pragma once
// The CLIP text tower at parity with transformers 4.31 CLIPTextTransformer (CLIPTextModel, and the text half of
// CLIPModel): token + position embeddings, pre-LN encoder layers under a causal mask, final_layer_norm, and the
// pooled output taken where input_ids is largest (4.31 always pools at argmax(input_ids), the first maximum; the
// eos_token_id rule of later versions does not exist there). SD1.5 (quick_gelu, 12 layers) and SD2 (gelu,
// 23 layers) text encoders differ only in config.
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "genzi/nn/clip_encoder.h"
#include "genzi/nn/json_config.h"

namespace genzi::nn {

// transformers 4.31 CLIPTextConfig; absent fields take its defaults (openai/clip-vit-base-patch32's text tower).
struct ClipTextConfig : ClipEncoderShape {
  ClipTextConfig() : ClipEncoderShape{512, 2048, 8, 12, Activation::quick_gelu, 1e-5} {}
  std::int64_t vocab_size = 49408;
  std::int64_t projection_dim = 512;  // used by CLIPTextModelWithProjection only
  std::int64_t max_position_embeddings = 77;
};

// The config's top-level fields (a CLIPTextModel's config.json, or CLIPModel's text_config as its own JsonConfig).
// Errors name json.file() and the field.
ClipTextConfig clip_text_config_from_json(const JsonConfig& json);

struct ClipTextOutput {
  at::Tensor last_hidden_state;  // [B, N, D], after final_layer_norm
  at::Tensor pooler_output;      // [B, D], last_hidden_state at argmax(input_ids)
};

class ClipTextModel {
 public:
  ClipTextModel() = default;
  ClipTextModel(ClipTextConfig config, at::Tensor token_embedding, at::Tensor position_embedding, ClipEncoder encoder,
                LayerNorm final_layer_norm);

  const ClipTextConfig& config() const { return config_; }
  // input_ids: [B, N] integer ids, 1 <= N <= max_position_embeddings (SD pads to 77), on the model's device.
  // Throws genzi::Error for other shapes or ids outside the vocabulary.
  ClipTextOutput forward(const at::Tensor& input_ids) const;

 private:
  ClipTextConfig config_;
  at::Tensor token_embedding_;     // [vocab, D]
  at::Tensor position_embedding_;  // [max_positions, D]
  ClipEncoder encoder_;
  LayerNorm final_layer_norm_;
};

// The tensors under `prefix` ("text_model." for CLIPTextModel and CLIPModel checkpoints). An
// `embeddings.position_ids` buffer, which older exports carry, is accepted and ignored.
ClipTextModel load_clip_text_transformer(Weights& weights, const std::string& prefix, const ClipTextConfig& config);

// A transformers CLIPTextModel folder (a diffusers pipeline's text_encoder/: config.json + model.safetensors or
// its fp16 variant), strictly loaded: any missing, mis-shaped or unused tensor is an error listing all of them.
ClipTextModel load_clip_text_model(const std::filesystem::path& dir, at::ScalarType dtype,
                                   at::Device device = at::kCPU);

}  // namespace genzi::nn
