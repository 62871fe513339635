#include "genzi/nn/resnet_block.h"

namespace genzi::nn {

at::Tensor ResnetBlock2D::operator()(const at::Tensor& x, const at::Tensor& temb) const {
  // Every intermediate is fresh, so activations and sums overwrite it (a UNet call allocates far less).
  at::Tensor h = conv1(activate_(activation, norm1(x)));
  if (time_emb_proj && temb.defined()) h.add_((*time_emb_proj)(activate(activation, temb)).unsqueeze(-1).unsqueeze(-1));
  h = conv2(activate_(activation, norm2(h)));
  return h.add_(conv_shortcut ? (*conv_shortcut)(x) : x);
}

ResnetBlock2D load_resnet_block(Weights& weights, const std::string& prefix, const ResnetBlockShape& shape) {
  ResnetBlock2D block;
  block.norm1 = load_group_norm(weights, prefix + ".norm1", shape.in, shape.groups, shape.eps);
  block.conv1 = load_conv2d(weights, prefix + ".conv1", shape.in, shape.out, 3, 1, 1);
  if (shape.temb_channels > 0) block.time_emb_proj = load_linear(weights, prefix + ".time_emb_proj", shape.temb_channels, shape.out);
  block.norm2 = load_group_norm(weights, prefix + ".norm2", shape.out, shape.groups, shape.eps);
  block.conv2 = load_conv2d(weights, prefix + ".conv2", shape.out, shape.out, 3, 1, 1);
  if (shape.in != shape.out) block.conv_shortcut = load_conv2d(weights, prefix + ".conv_shortcut", shape.in, shape.out, 1);
  block.activation = shape.activation;
  return block;
}

at::Tensor Downsample2D::operator()(const at::Tensor& x) const {
  return conv(asymmetric_padding ? at::constant_pad_nd(x, {0, 1, 0, 1}, 0) : x);
}

Downsample2D load_downsample(Weights& weights, const std::string& prefix, std::int64_t channels, bool asymmetric_padding) {
  return {.conv = load_conv2d(weights, prefix + ".conv", channels, channels, 3, 2, asymmetric_padding ? 0 : 1),
          .asymmetric_padding = asymmetric_padding};
}

at::Tensor Upsample2D::operator()(const at::Tensor& x, std::optional<std::pair<std::int64_t, std::int64_t>> size) const {
  // diffusers upsamples bf16 in float32: nearest interpolation has no bf16 kernel in older torch.
  const at::Tensor input = x.scalar_type() == at::kBFloat16 ? x.to(at::kFloat) : x;
  at::Tensor up = size ? at::upsample_nearest2d(input, {size->first, size->second})
                       : at::upsample_nearest2d(input, {2 * x.size(2), 2 * x.size(3)});
  return conv(up.to(x.scalar_type()));
}

Upsample2D load_upsample(Weights& weights, const std::string& prefix, std::int64_t channels) {
  return {.conv = load_conv2d(weights, prefix + ".conv", channels, channels, 3, 1, 1)};
}

}  // namespace genzi::nn
