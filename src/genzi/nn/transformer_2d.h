#pragma once
// diffusers' Transformer2DModel for continuous input (the UNet's attention blocks): GroupNorm, proj_in, a stack
// of BasicTransformerBlocks (self-attention, cross-attention on the text states, GEGLU feed-forward) and
// proj_out plus the input residual, under the checkpoint's names. Cross-attention probabilities can be captured.
#include <ATen/ATen.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "genzi/nn/attention.h"
#include "genzi/nn/layers.h"

namespace genzi::nn {

// Collects the cross-attention probabilities of every layer whose latent is tokens_side × tokens_side
// (GenZI's dynamic masks use the 16×16 layers at 512²): each appends [B, side², text tokens], averaged over
// heads, in forward order, so a caller can average over layers.
struct CrossAttentionCapture {
  std::int64_t tokens_side = 16;
  std::vector<at::Tensor> maps;
};

// diffusers' Attention with AttnProcessor: no q/k/v bias, to_out.0 with bias.
struct AttentionLayer {
  Linear to_q, to_k, to_v, to_out;
  std::int64_t heads = 1;
  double scale = 1.0;  // dim_head^-1/2
  bool upcast = false;
  // context undefined: self-attention. head_mean_probs: see AttentionOptions.
  at::Tensor operator()(const at::Tensor& x, const at::Tensor& context, std::int64_t max_score_bytes,
                        at::Tensor* head_mean_probs = nullptr) const;
};

struct BasicTransformerBlock {
  LayerNorm norm1;
  AttentionLayer attn1;
  LayerNorm norm2;
  AttentionLayer attn2;
  LayerNorm norm3;
  Linear ff_in;   // ff.net.0.proj (GEGLU: [hidden, gate] halves)
  Linear ff_out;  // ff.net.2
  // x: [B, N, dim], context: [B, T, ctx].
  at::Tensor operator()(const at::Tensor& x, const at::Tensor& context, std::int64_t max_score_bytes,
                        at::Tensor* cross_probs = nullptr) const;
};

struct Transformer2DShape {
  std::int64_t channels = 0;             // in_channels (= out_channels)
  std::int64_t heads = 1;                // the UNet's "attention_head_dim" quirk: a head count
  std::int64_t head_dim = 0;             // channels / heads in the UNet
  std::int64_t cross_attention_dim = 0;
  std::int64_t layers = 1;               // transformer_layers_per_block
  std::int64_t groups = 32;
  bool linear_projection = false;        // proj_in/proj_out Linear (SD2) or 1×1 Conv (SD1)
  bool upcast_attention = false;
};

struct Transformer2D {
  GroupNorm norm;  // eps 1e-6
  bool linear_projection = false;
  std::optional<Linear> proj_in_linear, proj_out_linear;
  std::optional<Conv2d> proj_in_conv, proj_out_conv;
  std::vector<BasicTransformerBlock> blocks;
  std::int64_t max_score_bytes = kDefaultMaxScoreBytes;
  // x: [B, C, h, w], context: [B, T, ctx] -> [B, C, h, w].
  at::Tensor operator()(const at::Tensor& x, const at::Tensor& context, CrossAttentionCapture* capture = nullptr) const;
};

Transformer2D load_transformer_2d(Weights& weights, const std::string& prefix, const Transformer2DShape& shape);

}  // namespace genzi::nn
