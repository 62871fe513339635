#include "genzi/nn/attention.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace genzi::nn {

at::Tensor split_heads(const at::Tensor& x, std::int64_t heads) {
  const std::int64_t batch = x.size(0), tokens = x.size(1), width = x.size(2);
  return x.view({batch, tokens, heads, width / heads}).transpose(1, 2);
}

at::Tensor merge_heads(const at::Tensor& x) {
  const std::int64_t batch = x.size(0), heads = x.size(1), tokens = x.size(2), dim = x.size(3);
  return x.transpose(1, 2).reshape({batch, tokens, heads * dim});
}

at::Tensor attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const AttentionOptions& options) {
  const std::int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2), dim = q.size(3);
  const std::int64_t groups = batch * heads;
  const at::ScalarType score_type = options.upcast ? at::kFloat : q.scalar_type();
  const std::int64_t row_bytes = groups * keys * static_cast<std::int64_t>(at::elementSize(score_type));
  const std::int64_t chunk = std::clamp<std::int64_t>(options.max_score_bytes / std::max<std::int64_t>(row_bytes, 1), 1, queries);

  // Heads as one contiguous batch of matrices, so that every product below is a plain batched GEMM without hidden
  // copies. The scale goes into q once (as diffusers' baddbmm folds it into the product) rather than over every
  // score.
  const at::TensorOptions score_options = q.options().dtype(score_type);
  at::Tensor qs = at::empty({batch, heads, queries, dim}, score_options);
  qs.copy_(q);
  if (options.scale != 1.0) qs.mul_(options.scale);
  qs = qs.view({groups, queries, dim});
  const at::Tensor kt = k.to(score_type).contiguous().view({groups, keys, dim}).transpose(1, 2);
  const at::Tensor vs = v.contiguous().view({groups, keys, dim});
  at::Tensor out = at::empty({groups, queries, dim}, v.options());

  // One score and one probability buffer for every chunk: fresh 64 MiB allocations per chunk cost page faults.
  const at::Tensor score_buffer = at::empty({groups * chunk * keys}, score_options);
  const at::Tensor prob_buffer = at::empty({groups * chunk * keys}, score_options);
  std::vector<at::Tensor> probabilities;
  for (std::int64_t begin = 0; begin < queries; begin += chunk) {
    const std::int64_t n = std::min(chunk, queries - begin);
    at::Tensor scores = score_buffer.narrow(0, 0, groups * n * keys).view({groups, n, keys});
    at::bmm_out(scores, qs.narrow(1, begin, n), kt);
    const at::Tensor scores4 = scores.view({batch, heads, n, keys});
    if (options.mask.defined()) {
      const at::Tensor mask = options.mask.dim() >= 2 && options.mask.size(-2) == queries
                                  ? options.mask.slice(-2, begin, begin + n)
                                  : options.mask;
      scores4.add_(mask.to(score_type));
    }
    if (options.causal) {
      const at::TensorOptions index_options = at::TensorOptions().dtype(at::kLong).device(scores.device());
      const at::Tensor rows = at::arange(begin, begin + n, index_options).unsqueeze(1);
      const at::Tensor cols = at::arange(keys, index_options).unsqueeze(0);
      scores4.masked_fill_(cols > rows, -std::numeric_limits<float>::infinity());
    }
    at::Tensor probs = prob_buffer.narrow(0, 0, groups * n * keys).view({groups, n, keys});
    at::_softmax_out(probs, scores, -1, /*half_to_float=*/false);
    if (options.head_mean_probs != nullptr) probabilities.push_back(probs.view({batch, heads, n, keys}).mean(1));
    at::Tensor chunk_out = out.narrow(1, begin, n);
    if (probs.scalar_type() == vs.scalar_type()) {
      at::bmm_out(chunk_out, probs, vs);
    } else {
      chunk_out.copy_(at::bmm(probs.to(vs.scalar_type()), vs));
    }
  }
  if (options.head_mean_probs != nullptr) *options.head_mean_probs = at::cat(probabilities, 1);
  return out.view({batch, heads, queries, dim});
}

}  // namespace genzi::nn
