#pragma once
// The few layer types the diffusers and transformers networks are made of, as weights plus a forward
// function. Each loader takes its tensors under the checkpoint's own names (`prefix` + ".weight" / ".bias").
#include <ATen/ATen.h>

#include <cstdint>
#include <string>

#include "genzi/nn/weights.h"

namespace genzi::nn {

struct Linear {
  at::Tensor weight;  // [out, in]
  at::Tensor bias;    // [out], or undefined
  at::Tensor operator()(const at::Tensor& x) const;
};
Linear load_linear(Weights& weights, const std::string& prefix, std::int64_t in, std::int64_t out, bool bias = true);

struct Conv2d {
  at::Tensor weight;  // [out, in, k, k]
  at::Tensor bias;    // [out], or undefined
  std::int64_t stride = 1;
  std::int64_t padding = 0;
  at::Tensor operator()(const at::Tensor& x) const;
};
Conv2d load_conv2d(Weights& weights, const std::string& prefix, std::int64_t in, std::int64_t out, std::int64_t kernel,
                   std::int64_t stride = 1, std::int64_t padding = 0, bool bias = true);

struct LayerNorm {
  at::Tensor weight;
  at::Tensor bias;
  double eps = 1e-5;
  at::Tensor operator()(const at::Tensor& x) const;
};
LayerNorm load_layer_norm(Weights& weights, const std::string& prefix, std::int64_t channels, double eps);

struct GroupNorm {
  at::Tensor weight;
  at::Tensor bias;
  std::int64_t groups = 32;
  double eps = 1e-5;
  at::Tensor operator()(const at::Tensor& x) const;  // x: [B, C, ...]
};
GroupNorm load_group_norm(Weights& weights, const std::string& prefix, std::int64_t channels, std::int64_t groups,
                          double eps);

// The activations the configs name ("hidden_act", "act_fn").
enum class Activation { gelu, quick_gelu, silu };
// Throws genzi::Error naming `file` and `field` for a name genzi does not implement.
Activation activation_from_name(const std::string& name, const std::string& file, const std::string& field);
at::Tensor activate(Activation activation, const at::Tensor& x);
// The same, overwriting `x` where libtorch has an in-place kernel (silu): for fresh intermediates only.
at::Tensor activate_(Activation activation, at::Tensor x);

}  // namespace genzi::nn
