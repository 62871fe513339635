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
  const std::int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2);
  const at::ScalarType score_type = options.upcast ? at::kFloat : q.scalar_type();
  const std::int64_t row_bytes = batch * heads * keys * static_cast<std::int64_t>(at::elementSize(score_type));
  const std::int64_t chunk = std::clamp<std::int64_t>(options.max_score_bytes / std::max<std::int64_t>(row_bytes, 1), 1, queries);
  const at::Tensor kt = (options.upcast ? k.to(at::kFloat) : k).transpose(-1, -2);

  std::vector<at::Tensor> outputs;
  std::vector<at::Tensor> probabilities;
  for (std::int64_t begin = 0; begin < queries; begin += chunk) {
    const std::int64_t end = std::min(begin + chunk, queries);
    at::Tensor q_chunk = q.slice(2, begin, end);
    if (options.upcast) q_chunk = q_chunk.to(at::kFloat);
    at::Tensor scores = at::matmul(q_chunk, kt).mul_(options.scale);
    if (options.mask.defined()) {
      const at::Tensor mask = options.mask.dim() >= 2 && options.mask.size(-2) == queries
                                  ? options.mask.slice(-2, begin, end)
                                  : options.mask;
      scores.add_(mask.to(scores.scalar_type()));
    }
    if (options.causal) {
      const at::Tensor rows = at::arange(begin, end, at::kLong).unsqueeze(1);
      const at::Tensor cols = at::arange(keys, at::kLong).unsqueeze(0);
      scores.masked_fill_(cols > rows, -std::numeric_limits<float>::infinity());
    }
    at::Tensor probs = at::softmax(scores, -1).to(v.scalar_type());
    if (options.head_mean_probs != nullptr) probabilities.push_back(probs.mean(1));
    outputs.push_back(at::matmul(probs, v));
  }
  if (options.head_mean_probs != nullptr) *options.head_mean_probs = at::cat(probabilities, 1);
  return outputs.size() == 1 ? outputs.front() : at::cat(outputs, 2);
}

}  // namespace genzi::nn
