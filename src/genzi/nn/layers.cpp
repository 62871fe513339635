#include "genzi/nn/layers.h"

#include "genzi/core/error.h"
#include "genzi/nn/winograd_conv.h"

namespace genzi::nn {

at::Tensor Linear::operator()(const at::Tensor& x) const { return at::linear(x, weight, bias); }

Linear load_linear(Weights& weights, const std::string& prefix, std::int64_t in, std::int64_t out, bool bias) {
  Linear layer;
  layer.weight = weights.take(prefix + ".weight", {out, in});
  if (bias) layer.bias = weights.take(prefix + ".bias", {out});
  return layer;
}

at::Tensor Conv2d::operator()(const at::Tensor& x) const {
  if (winograd_applies(x, weight, stride, padding)) return winograd_conv3x3(x, weight, bias);
  return at::conv2d(x, weight, bias, stride, padding);
}

Conv2d load_conv2d(Weights& weights, const std::string& prefix, std::int64_t in, std::int64_t out, std::int64_t kernel,
                   std::int64_t stride, std::int64_t padding, bool bias) {
  Conv2d layer;
  layer.weight = weights.take(prefix + ".weight", {out, in, kernel, kernel});
  if (bias) layer.bias = weights.take(prefix + ".bias", {out});
  layer.stride = stride;
  layer.padding = padding;
  return layer;
}

at::Tensor LayerNorm::operator()(const at::Tensor& x) const {
  return at::layer_norm(x, {weight.size(0)}, weight, bias, eps);
}

LayerNorm load_layer_norm(Weights& weights, const std::string& prefix, std::int64_t channels, double eps) {
  return {.weight = weights.take(prefix + ".weight", {channels}), .bias = weights.take(prefix + ".bias", {channels}),
          .eps = eps};
}

at::Tensor GroupNorm::operator()(const at::Tensor& x) const { return at::group_norm(x, groups, weight, bias, eps); }

GroupNorm load_group_norm(Weights& weights, const std::string& prefix, std::int64_t channels, std::int64_t groups,
                          double eps) {
  require(groups > 0 && channels % groups == 0, "channels are not divisible by the norm groups",
          {.field = prefix, .value = std::to_string(channels), .expected = "a multiple of " + std::to_string(groups)});
  return {.weight = weights.take(prefix + ".weight", {channels}), .bias = weights.take(prefix + ".bias", {channels}),
          .groups = groups, .eps = eps};
}

Activation activation_from_name(const std::string& name, const std::string& file, const std::string& field) {
  if (name == "gelu") return Activation::gelu;
  if (name == "quick_gelu") return Activation::quick_gelu;
  if (name == "silu" || name == "swish") return Activation::silu;
  throw Error("unsupported activation", {.file = file, .field = field, .value = name, .expected = "gelu, quick_gelu or silu"});
}

at::Tensor activate(Activation activation, const at::Tensor& x) {
  switch (activation) {
    case Activation::gelu: return at::gelu(x);
    case Activation::quick_gelu: return x * at::sigmoid(1.702 * x);
    case Activation::silu: return at::silu(x);
  }
  return x;
}

at::Tensor activate_(Activation activation, at::Tensor x) {
  return activation == Activation::silu ? at::silu_(x) : activate(activation, x);
}

}  // namespace genzi::nn
