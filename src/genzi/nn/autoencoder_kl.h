#pragma once
// diffusers' AutoencoderKL (the Stable Diffusion VAE, diffusers 0.21 models/autoencoder_kl.py and models/vae.py):
// images in [-1, 1] <-> a diagonal Gaussian over latents, with every size taken from the vae/ folder's config.
// The scaled latents the UNet sees are scaling_factor · z (model-facts §1.3, §1.7).
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "genzi/nn/attention.h"
#include "genzi/nn/json_config.h"
#include "genzi/nn/layers.h"
#include "genzi/nn/resnet_block.h"
#include "genzi/nn/weights.h"

namespace genzi::nn {

// The config.json fields AutoencoderKL reads, with diffusers' defaults. sample_size and force_upcast do not
// change the network and are ignored.
struct AutoencoderKlConfig {
  std::int64_t in_channels = 3;
  std::int64_t out_channels = 3;
  std::int64_t latent_channels = 4;
  std::vector<std::int64_t> block_out_channels{64};
  std::int64_t layers_per_block = 1;
  std::int64_t norm_num_groups = 32;
  Activation activation = Activation::silu;
  double scaling_factor = 0.18215;
  // Newer diffusers releases can switch these off; 0.21 always has them (true is its behaviour).
  bool use_quant_conv = true;
  bool use_post_quant_conv = true;
  bool mid_block_add_attention = true;
};

// Reads a vae/config.json; throws naming the file and field for block types genzi does not implement or
// block lists of different lengths.
AutoencoderKlConfig autoencoder_kl_config_from_json(const JsonConfig& config);

// DiagonalGaussianDistribution: the encoder's moments split into mean and logvar (clamped to [-30, 20]).
struct GaussianPosterior {
  at::Tensor mean;    // [B, latent, h, w]
  at::Tensor logvar;  // clamped
  at::Tensor std;     // exp(0.5 · logvar)

  // mean + std · noise. diffusers draws the noise with randn from the pipeline's generator; the caller passes it
  // so that a run can be given the same noise. `noise` must have mean's shape.
  at::Tensor sample(const at::Tensor& noise) const;
  const at::Tensor& mode() const { return mean; }
};

// The mid-block's single-head self-attention over the H·W positions (diffusers' Attention with group_norm,
// residual_connection and _from_deprecated_attn_block; one head of all channels, softmax in float32).
struct VaeMidAttention {
  GroupNorm group_norm;
  Linear to_q, to_k, to_v, to_out;
  at::Tensor operator()(const at::Tensor& x, std::int64_t max_score_bytes) const;
};

// resnet, [attention, resnet] (UNetMidBlock2D with one layer and no time embedding).
struct VaeMidBlock {
  ResnetBlock2D first;
  std::optional<VaeMidAttention> attention;  // absent when mid_block_add_attention is false
  ResnetBlock2D second;
  at::Tensor operator()(const at::Tensor& x, std::int64_t max_score_bytes) const;
};

// DownEncoderBlock2D: resnets, then a downsampler on every block but the last.
struct VaeDownBlock {
  std::vector<ResnetBlock2D> resnets;
  std::optional<Downsample2D> downsampler;
};

// UpDecoderBlock2D: layers_per_block + 1 resnets, then an upsampler on every block but the last.
struct VaeUpBlock {
  std::vector<ResnetBlock2D> resnets;
  std::optional<Upsample2D> upsampler;
};

struct VaeEncoder {
  Conv2d conv_in;
  std::vector<VaeDownBlock> down_blocks;
  VaeMidBlock mid_block;
  GroupNorm conv_norm_out;
  Conv2d conv_out;  // to 2 · latent channels (mean and logvar)
  at::Tensor operator()(const at::Tensor& image, std::int64_t max_score_bytes) const;
};

struct VaeDecoder {
  Conv2d conv_in;
  VaeMidBlock mid_block;
  std::vector<VaeUpBlock> up_blocks;
  GroupNorm conv_norm_out;
  Conv2d conv_out;
  at::Tensor operator()(const at::Tensor& z, std::int64_t max_score_bytes) const;
};

class AutoencoderKL {
 public:
  // Takes every tensor the config implies from `weights` (current or legacy attention names) and calls
  // weights.finish(), so a folder that does not match its config throws one error listing every problem.
  AutoencoderKL(AutoencoderKlConfig config, Weights& weights);

  const AutoencoderKlConfig& config() const { return config_; }
  at::ScalarType dtype() const { return dtype_; }

  // image: [B, in_channels, H, W] in [-1, 1], H and W multiples of 2^(blocks-1). Computed in the weights' dtype.
  GaussianPosterior encode(const at::Tensor& image) const;
  // scaling_factor · (mean + std · noise): the latents the inpainting pipeline feeds the UNet.
  at::Tensor encode_to_latents(const at::Tensor& image, const at::Tensor& noise) const;
  // The image for UNet-scale latents: decode_z(latents / scaling_factor).
  at::Tensor decode(const at::Tensor& latents) const;
  // The image for unscaled latents z (diffusers' AutoencoderKL.decode).
  at::Tensor decode_z(const at::Tensor& z) const;

  // The mid-block attention's score budget per block of queries (see attention.h); 4096 positions at 512².
  void set_attention_max_score_bytes(std::int64_t bytes) { max_score_bytes_ = bytes; }

 private:
  AutoencoderKlConfig config_;
  at::ScalarType dtype_;
  VaeEncoder encoder_;
  VaeDecoder decoder_;
  std::optional<Conv2d> quant_conv_;
  std::optional<Conv2d> post_quant_conv_;
  std::int64_t max_score_bytes_ = kDefaultMaxScoreBytes;
};

// A diffusers vae/ folder (config.json + diffusion_pytorch_model[.variant].safetensors), weights in `dtype`
// on `device`.
AutoencoderKL load_autoencoder_kl(const std::filesystem::path& dir, at::ScalarType dtype = at::kFloat,
                                  const std::string& variant = "", at::Device device = at::kCPU);

}  // namespace genzi::nn
