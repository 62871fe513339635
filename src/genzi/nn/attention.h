#pragma once
// Scaled dot-product attention without fused kernels (libtorch 1.13 has none): queries are processed in
// blocks of rows, one head at a time, so the scores held at once stay under a byte budget per thread (at 512²,
// SD's 4096×4096 scores per head would otherwise take 1 GiB for a CFG batch) and stay in cache between the two
// products. Cross-attention can hand back its probabilities for capture.
#include <ATen/ATen.h>

#include <cstdint>

namespace genzi::nn {

// 128 query rows against 4096 keys in float32: a block's scores fit the L2 and L3 caches of a core.
inline constexpr std::int64_t kDefaultMaxScoreBytes = std::int64_t{2} << 20;

struct AttentionOptions {
  double scale = 1.0;           // the q·kᵀ product's alpha (usually 1/√head_dim): summed, scaled, then rounded once
  at::Tensor mask{};            // additive, broadcastable to [B, H, Nq, Nk]; undefined for none
  bool causal = false;          // query i sees keys 0..i (CLIP's text tower)
  bool upcast = false;          // scores and softmax in float32 whatever the input dtype (diffusers' upcast_attention)
  bool upcast_softmax = false;  // scores rounded to the input dtype, the softmax in float32 (diffusers' upcast_softmax)
  std::int64_t max_score_bytes = kDefaultMaxScoreBytes;  // the scores of one query block and one head
  at::Tensor* head_mean_probs = nullptr;  // when set: the softmax probabilities averaged over heads, [B, Nq, Nk]
};

// q: [B, H, Nq, D], k and v: [B, H, Nk, D] -> [B, H, Nq, D].
at::Tensor attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const AttentionOptions& options);

// [B, N, H·D] <-> [B, H, N, D].
at::Tensor split_heads(const at::Tensor& x, std::int64_t heads);
at::Tensor merge_heads(const at::Tensor& x);

}  // namespace genzi::nn
