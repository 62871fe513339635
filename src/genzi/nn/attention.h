#pragma once
// Scaled dot-product attention without fused kernels (libtorch 1.13 has none): queries are processed in
// chunks so the score matrix held at once stays under a byte budget (at 512², SD's 4096×4096 scores per head
// would otherwise take 1 GiB for a CFG batch). Cross-attention can hand back its probabilities for capture.
#include <ATen/ATen.h>

#include <cstdint>

namespace genzi::nn {

struct AttentionOptions {
  double scale = 1.0;           // applied to q·kᵀ (usually 1/√head_dim)
  at::Tensor mask{};            // additive, broadcastable to [B, H, Nq, Nk]; undefined for none
  bool causal = false;          // query i sees keys 0..i (CLIP's text tower)
  bool upcast = false;          // scores and softmax in float32 whatever the input dtype (diffusers' upcast_attention)
  std::int64_t max_score_bytes = std::int64_t{64} << 20;
  at::Tensor* head_mean_probs = nullptr;  // when set: the softmax probabilities averaged over heads, [B, Nq, Nk]
};

// q: [B, H, Nq, D], k and v: [B, H, Nk, D] -> [B, H, Nq, D].
at::Tensor attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const AttentionOptions& options);

// [B, N, H·D] <-> [B, H, N, D].
at::Tensor split_heads(const at::Tensor& x, std::int64_t heads);
at::Tensor merge_heads(const at::Tensor& x);

}  // namespace genzi::nn
