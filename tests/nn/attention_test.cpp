#include "genzi/nn/attention.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/types.h>

#include <cmath>

namespace genzi::nn {
namespace {

// softmax(q kᵀ · scale + mask) v, all at once: what the chunked version must reproduce.
at::Tensor full_attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, double scale,
                          const at::Tensor& mask = {}) {
  at::Tensor scores = at::matmul(q, k.transpose(-1, -2)) * scale;
  if (mask.defined()) scores = scores + mask;
  return at::matmul(at::softmax(scores, -1), v);
}

TEST(Attention, ChunksMatchTheFullComputation) {
  at::manual_seed(1);
  const at::Tensor q = at::randn({2, 3, 37, 8}), k = at::randn({2, 3, 19, 8}), v = at::randn({2, 3, 19, 8});
  const double scale = 1 / std::sqrt(8.0);
  // A budget of one query row per chunk for a whole batch: 37 chunks.
  const AttentionOptions tiny{.scale = scale, .max_score_bytes = 2 * 3 * 19 * 4};
  EXPECT_LT((attention(q, k, v, tiny) - full_attention(q, k, v, scale)).abs().max().item<double>(), 1e-6);
  EXPECT_LT((attention(q, k, v, {.scale = scale}) - full_attention(q, k, v, scale)).abs().max().item<double>(), 1e-6);
}

TEST(Attention, CausalAndAdditiveMasks) {
  at::manual_seed(2);
  const at::Tensor q = at::randn({1, 2, 6, 4}), k = at::randn({1, 2, 6, 4}), v = at::randn({1, 2, 6, 4});
  const at::Tensor causal = at::triu(at::full({6, 6}, -1e9), 1);
  const AttentionOptions options{.scale = 0.5, .causal = true, .max_score_bytes = 1};
  EXPECT_LT((attention(q, k, v, options) - full_attention(q, k, v, 0.5, causal)).abs().max().item<double>(), 1e-6);
  EXPECT_LT((attention(q, k, v, {.scale = 0.5, .mask = causal, .max_score_bytes = 1}) - full_attention(q, k, v, 0.5, causal))
                .abs().max().item<double>(), 1e-6);
}

TEST(Attention, HandsBackHeadMeanProbabilities) {
  at::manual_seed(3);
  const at::Tensor q = at::randn({2, 4, 10, 8}), k = at::randn({2, 4, 7, 8}), v = at::randn({2, 4, 7, 8});
  at::Tensor probs;
  attention(q, k, v, {.scale = 0.25, .max_score_bytes = 2 * 4 * 7 * 4 * 3, .head_mean_probs = &probs});
  const at::Tensor expected = at::softmax(at::matmul(q, k.transpose(-1, -2)) * 0.25, -1).mean(1);
  ASSERT_EQ(probs.sizes(), expected.sizes());
  EXPECT_LT((probs - expected).abs().max().item<double>(), 1e-6);
}

TEST(Attention, UpcastKeepsBfloat16InputsAccurate) {
  at::manual_seed(4);
  const at::Tensor q = at::randn({1, 2, 16, 8}), k = at::randn({1, 2, 16, 8}), v = at::randn({1, 2, 16, 8});
  const at::Tensor out = attention(q.to(at::kBFloat16), k.to(at::kBFloat16), v.to(at::kBFloat16), {.scale = 0.35, .upcast = true});
  EXPECT_EQ(out.scalar_type(), at::kBFloat16);
  EXPECT_LT((out.to(at::kFloat) - full_attention(q, k, v, 0.35)).abs().max().item<double>(), 0.05);
}

// The row blocks run on two threads (the tests otherwise run on one), with a mask, probabilities and an odd
// row count per block; afterwards ATen still sees two threads (it reads OpenMP's thread count, as OpenBLAS does).
TEST(Attention, TwoThreadsGiveTheSameResultAndLeaveTheThreadCount) {
  const int threads_before = at::get_num_threads();
  at::set_num_threads(2);
  at::manual_seed(5);
  const at::Tensor q = at::randn({1, 3, 45, 8}), k = at::randn({1, 3, 23, 8}), v = at::randn({1, 3, 23, 6});
  const at::Tensor mask = at::randn({1, 1, 45, 23});
  at::Tensor probs;
  const at::Tensor out = attention(q, k, v, {.scale = 0.3, .mask = mask, .max_score_bytes = 7 * 23 * 4, .head_mean_probs = &probs});
  const int threads_after = at::get_num_threads();
  at::set_num_threads(threads_before);
  EXPECT_LT((out - full_attention(q, k, v, 0.3, mask)).abs().max().item<double>(), 1e-6);
  const at::Tensor expected = at::softmax(at::matmul(q, k.transpose(-1, -2)) * 0.3 + mask, -1).mean(1);
  EXPECT_LT((probs - expected).abs().max().item<double>(), 1e-6);
  EXPECT_EQ(threads_after, 2);
}

TEST(Attention, HeadsSplitAndMergeBack) {
  const at::Tensor x = at::randn({2, 5, 12});
  const at::Tensor heads = split_heads(x, 3);
  EXPECT_EQ(heads.sizes(), (std::vector<std::int64_t>{2, 3, 5, 4}));
  EXPECT_TRUE(at::equal(merge_heads(heads), x));
}

}  // namespace
}  // namespace genzi::nn
