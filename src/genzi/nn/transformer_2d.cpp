#include "genzi/nn/transformer_2d.h"

#include <cmath>

#include "genzi/nn/attention.h"

namespace genzi::nn {
namespace {

AttentionLayer load_attention_layer(Weights& weights, const std::string& prefix, std::int64_t dim,
                                    std::int64_t context_dim, const Transformer2DShape& shape) {
  const std::int64_t inner = shape.heads * shape.head_dim;
  return {.to_q = load_linear(weights, prefix + ".to_q", dim, inner, false),
          .to_k = load_linear(weights, prefix + ".to_k", context_dim, inner, false),
          .to_v = load_linear(weights, prefix + ".to_v", context_dim, inner, false),
          .to_out = load_linear(weights, prefix + ".to_out.0", inner, dim),
          .heads = shape.heads,
          .scale = 1.0 / std::sqrt(static_cast<double>(shape.head_dim)),
          .upcast = shape.upcast_attention};
}

BasicTransformerBlock load_basic_block(Weights& weights, const std::string& prefix, const Transformer2DShape& shape) {
  const std::int64_t dim = shape.heads * shape.head_dim;
  const std::int64_t ff_inner = 4 * dim;  // FeedForward's mult = 4
  return {.norm1 = load_layer_norm(weights, prefix + ".norm1", dim, 1e-5),
          .attn1 = load_attention_layer(weights, prefix + ".attn1", dim, dim, shape),
          .norm2 = load_layer_norm(weights, prefix + ".norm2", dim, 1e-5),
          .attn2 = load_attention_layer(weights, prefix + ".attn2", dim, shape.cross_attention_dim, shape),
          .norm3 = load_layer_norm(weights, prefix + ".norm3", dim, 1e-5),
          .ff_in = load_linear(weights, prefix + ".ff.net.0.proj", dim, 2 * ff_inner),
          .ff_out = load_linear(weights, prefix + ".ff.net.2", ff_inner, dim)};
}

}  // namespace

at::Tensor AttentionLayer::operator()(const at::Tensor& x, const at::Tensor& context, std::int64_t max_score_bytes,
                                      at::Tensor* head_mean_probs) const {
  const at::Tensor& source = context.defined() ? context : x;
  const at::Tensor q = split_heads(to_q(x), heads);
  const at::Tensor k = split_heads(to_k(source), heads);
  const at::Tensor v = split_heads(to_v(source), heads);
  const at::Tensor out = attention(
      q, k, v, {.scale = scale, .upcast = upcast, .max_score_bytes = max_score_bytes, .head_mean_probs = head_mean_probs});
  return to_out(merge_heads(out));
}

at::Tensor BasicTransformerBlock::operator()(const at::Tensor& x, const at::Tensor& context,
                                             std::int64_t max_score_bytes, at::Tensor* cross_probs) const {
  // The residual sums and the gate overwrite fresh intermediates (fewer full-size allocations per call).
  at::Tensor h = attn1(norm1(x), {}, max_score_bytes).add_(x);
  h = attn2(norm2(h), context, max_score_bytes, cross_probs).add_(h);
  const std::vector<at::Tensor> halves = ff_in(norm3(h)).chunk(2, -1);
  return ff_out(at::gelu(halves[1]).mul_(halves[0])).add_(h);
}

at::Tensor Transformer2D::operator()(const at::Tensor& x, const at::Tensor& context, CrossAttentionCapture* capture) const {
  const std::int64_t batch = x.size(0), height = x.size(2), width = x.size(3);
  const bool captured = capture != nullptr && height == capture->tokens_side && width == capture->tokens_side;
  // [B, C, h, w] -> [B, h·w, C]; the conv projection acts before the reshape, the linear one after (as diffusers).
  const auto to_tokens = [&](const at::Tensor& t) { return t.permute({0, 2, 3, 1}).reshape({batch, height * width, t.size(1)}); };
  at::Tensor h = norm(x);
  h = linear_projection ? (*proj_in_linear)(to_tokens(h)) : to_tokens((*proj_in_conv)(h));
  for (const BasicTransformerBlock& block : blocks) {
    at::Tensor probs;
    h = block(h, context, max_score_bytes, captured ? &probs : nullptr);
    if (captured) capture->maps.push_back(probs);
  }
  const auto to_image = [&](const at::Tensor& t) { return t.reshape({batch, height, width, t.size(2)}).permute({0, 3, 1, 2}).contiguous(); };
  h = linear_projection ? to_image((*proj_out_linear)(h)) : (*proj_out_conv)(to_image(h));
  return h.add_(x);
}

Transformer2D load_transformer_2d(Weights& weights, const std::string& prefix, const Transformer2DShape& shape) {
  const std::int64_t inner = shape.heads * shape.head_dim;
  Transformer2D transformer;
  transformer.norm = load_group_norm(weights, prefix + ".norm", shape.channels, shape.groups, 1e-6);
  transformer.linear_projection = shape.linear_projection;
  if (shape.linear_projection) {
    transformer.proj_in_linear = load_linear(weights, prefix + ".proj_in", shape.channels, inner);
  } else {
    transformer.proj_in_conv = load_conv2d(weights, prefix + ".proj_in", shape.channels, inner, 1);
  }
  for (std::int64_t i = 0; i < shape.layers; ++i) {
    transformer.blocks.push_back(load_basic_block(weights, prefix + ".transformer_blocks." + std::to_string(i), shape));
  }
  if (shape.linear_projection) {
    transformer.proj_out_linear = load_linear(weights, prefix + ".proj_out", inner, shape.channels);
  } else {
    transformer.proj_out_conv = load_conv2d(weights, prefix + ".proj_out", inner, shape.channels, 1);
  }
  return transformer;
}

}  // namespace genzi::nn
