#pragma once
// diffusers' UNet2DConditionModel (0.21.4) as the Stable Diffusion (inpainting) checkpoints configure it: conv_in,
// a sinusoidal timestep embedding, CrossAttnDownBlock2D / DownBlock2D levels, UNetMidBlock2DCrossAttn,
// UpBlock2D / CrossAttnUpBlock2D levels with skip concatenation, and GroupNorm-SiLU-conv_out. Every size comes
// from config.json; configuration options genzi does not implement are refused naming the field.
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "genzi/nn/json_config.h"
#include "genzi/nn/resnet_block.h"
#include "genzi/nn/transformer_2d.h"

namespace genzi::nn {

struct UNet2DConditionConfig {
  std::int64_t in_channels = 4;
  std::int64_t out_channels = 4;
  bool center_input_sample = false;
  bool flip_sin_to_cos = true;
  double freq_shift = 0;
  std::vector<std::string> down_block_types;  // "CrossAttnDownBlock2D" or "DownBlock2D"
  std::vector<std::string> up_block_types;    // "CrossAttnUpBlock2D" or "UpBlock2D"
  std::vector<std::int64_t> block_out_channels;
  std::vector<std::int64_t> layers_per_block;              // per down block
  std::vector<std::int64_t> attention_heads;               // config "attention_head_dim": a head COUNT per down block
  std::vector<std::int64_t> cross_attention_dim;           // per down block
  std::vector<std::int64_t> transformer_layers_per_block;  // per down block
  bool use_linear_projection = false;
  bool upcast_attention = false;
  std::int64_t norm_num_groups = 32;
  double norm_eps = 1e-5;
  Activation activation = Activation::silu;  // act_fn
  std::int64_t time_embed_dim = 0;           // time_embedding_dim, or 4 · block_out_channels[0]
  std::int64_t conv_in_kernel = 3;
  std::int64_t conv_out_kernel = 3;
};

// Reads and checks a UNet config.json; errors name the file and the field.
UNet2DConditionConfig read_unet_config(const JsonConfig& config);

// One down or up level; a plain DownBlock2D / UpBlock2D has no attentions.
struct UNetDownBlock {
  std::vector<ResnetBlock2D> resnets;
  std::vector<Transformer2D> attentions;
  std::optional<Downsample2D> downsampler;
};
struct UNetUpBlock {
  std::vector<ResnetBlock2D> resnets;
  std::vector<Transformer2D> attentions;
  std::optional<Upsample2D> upsampler;
};
struct UNetMidBlock {
  std::vector<ResnetBlock2D> resnets;  // one more than attentions
  std::vector<Transformer2D> attentions;
};

class UNet2DCondition {
 public:
  // Takes every tensor from `weights` (call weights.finish() afterwards to report problems).
  UNet2DCondition(UNet2DConditionConfig config, Weights& weights);

  const UNet2DConditionConfig& config() const { return config_; }
  at::ScalarType dtype() const { return conv_in_.weight.scalar_type(); }
  at::Device device() const { return conv_in_.weight.device(); }
  // The byte budget of one attention score block (see AttentionOptions::max_score_bytes).
  void set_max_score_bytes(std::int64_t bytes);

  // sample: [B, in_channels, h, w] (any h, w: odd sizes upsample to the skip's size as diffusers does),
  // timestep: a 0-d or [B] tensor, encoder_hidden_states: [B, T, cross_attention_dim] -> [B, out_channels, h, w].
  at::Tensor forward(const at::Tensor& sample, const at::Tensor& timestep, const at::Tensor& encoder_hidden_states,
                     CrossAttentionCapture* capture = nullptr) const;
  at::Tensor forward(const at::Tensor& sample, std::int64_t timestep, const at::Tensor& encoder_hidden_states,
                     CrossAttentionCapture* capture = nullptr) const;

 private:
  UNet2DConditionConfig config_;
  Conv2d conv_in_;
  Linear time_linear_1_, time_linear_2_;
  std::vector<UNetDownBlock> down_blocks_;
  UNetMidBlock mid_block_;
  std::vector<UNetUpBlock> up_blocks_;
  GroupNorm conv_norm_out_;
  Conv2d conv_out_;
};

// A diffusers unet/ folder (config.json + diffusion_pytorch_model[.variant].safetensors), loaded strictly in
// `dtype` onto `device`.
UNet2DCondition load_unet_2d_condition(const std::filesystem::path& dir, at::ScalarType dtype = at::kFloat,
                                       const std::string& variant = "", at::Device device = at::kCPU);

// diffusers' get_timestep_embedding: [N] timesteps -> [N, dim] float32 sinusoids.
at::Tensor timestep_embedding(const at::Tensor& timesteps, std::int64_t dim, bool flip_sin_to_cos, double freq_shift);

}  // namespace genzi::nn
