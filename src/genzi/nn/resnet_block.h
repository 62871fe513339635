#pragma once
// The convolutional blocks diffusers' UNet and VAE share (diffusers' ResnetBlock2D, Downsample2D,
// Upsample2D), under the checkpoint's names.
#include <ATen/ATen.h>

#include <cstdint>
#include <optional>
#include <string>

#include "genzi/nn/layers.h"

namespace genzi::nn {

// h = conv1(act(norm1(x))) [+ time_emb_proj(act(temb))], h = conv2(act(norm2(h))), out = shortcut(x) + h.
struct ResnetBlock2D {
  GroupNorm norm1;
  Conv2d conv1;
  std::optional<Linear> time_emb_proj;  // the UNet's blocks; the VAE's have none
  GroupNorm norm2;
  Conv2d conv2;
  std::optional<Conv2d> conv_shortcut;  // a 1×1 conv when the channel count changes
  Activation activation = Activation::silu;
  // temb: [B, temb_channels], or undefined for blocks without a time embedding.
  at::Tensor operator()(const at::Tensor& x, const at::Tensor& temb = {}) const;
};

struct ResnetBlockShape {
  std::int64_t in = 0;
  std::int64_t out = 0;
  std::int64_t temb_channels = 0;  // 0: no time embedding
  std::int64_t groups = 32;
  double eps = 1e-5;
  Activation activation = Activation::silu;
};
ResnetBlock2D load_resnet_block(Weights& weights, const std::string& prefix, const ResnetBlockShape& shape);

// A 3×3 stride-2 conv. The UNet pads by 1 on every side; the VAE pads (0, 1, 0, 1) and convolves unpadded.
struct Downsample2D {
  Conv2d conv;
  bool asymmetric_padding = false;
  at::Tensor operator()(const at::Tensor& x) const;
};
Downsample2D load_downsample(Weights& weights, const std::string& prefix, std::int64_t channels, bool asymmetric_padding);

// Nearest-neighbour ×2 (or to `size` when the skip tensor is odd-sized), then a 3×3 conv.
struct Upsample2D {
  Conv2d conv;
  at::Tensor operator()(const at::Tensor& x, std::optional<std::pair<std::int64_t, std::int64_t>> size = {}) const;
};
Upsample2D load_upsample(Weights& weights, const std::string& prefix, std::int64_t channels);

}  // namespace genzi::nn
