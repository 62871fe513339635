#include "genzi/nn/attention.h"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <limits>

// libgomp's entry point, declared here instead of through <omp.h>, which only GCC's own include directory holds.
extern "C" void omp_set_num_threads(int threads);

namespace genzi::nn {
namespace {

std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return (a + b - 1) / b; }

// Rows per query block: the scores of one block and one head fit the byte budget, and there are at least two
// blocks per thread so that no core idles on a small batch.
std::int64_t rows_per_block(std::int64_t batch, std::int64_t queries, std::int64_t keys, std::int64_t element_bytes,
                            std::int64_t max_score_bytes) {
  const std::int64_t by_budget = max_score_bytes / std::max<std::int64_t>(keys * element_bytes, 1);
  const std::int64_t blocks_for_threads = ceil_div(2 * at::get_num_threads(), batch);
  return std::clamp<std::int64_t>(std::min(by_budget, ceil_div(queries, blocks_for_threads)), 1, queries);
}

}  // namespace

at::Tensor split_heads(const at::Tensor& x, std::int64_t heads) {
  const std::int64_t batch = x.size(0), tokens = x.size(1), width = x.size(2);
  return x.view({batch, tokens, heads, width / heads}).transpose(1, 2);
}

at::Tensor merge_heads(const at::Tensor& x) {
  const std::int64_t batch = x.size(0), heads = x.size(1), tokens = x.size(2), dim = x.size(3);
  return x.transpose(1, 2).reshape({batch, tokens, heads * dim});
}

at::Tensor attention(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const AttentionOptions& options) {
  // One profiler range for the whole call: the products that run on the worker threads are not this thread's ops.
  RECORD_USER_SCOPE("genzi::attention");
  const std::int64_t batch = q.size(0), heads = q.size(1), queries = q.size(2), keys = k.size(2), dim = q.size(3);
  const std::int64_t value_dim = v.size(3);
  const at::ScalarType score_type = options.upcast ? at::kFloat : q.scalar_type();
  const at::TensorOptions score_options = q.options().dtype(score_type);
  const bool float_softmax = options.upcast_softmax && score_type != at::kFloat;
  const std::int64_t rows = rows_per_block(batch, queries, keys, static_cast<std::int64_t>(at::elementSize(score_type)),
                                           options.max_score_bytes);
  const std::int64_t blocks = ceil_div(queries, rows);

  // Contiguous [B·H, N, D] operands, so each head's products are plain GEMMs on row blocks.
  const at::Tensor qs = q.to(score_type).contiguous().view({batch * heads, queries, dim});
  const at::Tensor ks = k.to(score_type).contiguous().view({batch * heads, keys, dim});
  const at::Tensor vs = v.contiguous().view({batch * heads, keys, value_dim});
  const at::Tensor mask = options.mask.defined() ? options.mask.to(score_type).expand({batch, heads, queries, keys})
                                                 : at::Tensor{};
  at::Tensor out = at::empty({batch * heads, queries, value_dim}, v.options());
  // Summed in float32 whatever the score type, as a mean over heads would accumulate.
  at::Tensor head_sum =
      options.head_mean_probs != nullptr ? at::zeros({batch, queries, keys}, score_options.dtype(at::kFloat)) : at::Tensor{};

  // One task per (batch element, query block), its heads one after another: a block's scores (the byte budget,
  // about 2 MiB) stay in cache from the product through the softmax into the second product, where whole-batch
  // chunks went through memory three times. The threads split the tasks, so each product runs on one thread:
  // OpenBLAS reads the OpenMP thread count, which inside the region is set to 1 for this thread only.
  at::parallel_for(0, batch * blocks, 1, [&](std::int64_t first, std::int64_t last) {
    if (at::in_parallel_region()) omp_set_num_threads(1);
    const at::Tensor score_block = at::empty({rows, keys}, score_options);
    const at::Tensor float_block =
        float_softmax ? at::empty({rows, keys}, score_options.dtype(at::kFloat)) : at::Tensor{};
    for (std::int64_t task = first; task < last; ++task) {
      const std::int64_t b = task / blocks, begin = (task % blocks) * rows, n = std::min(rows, queries - begin);
      at::Tensor scores = score_block.narrow(0, 0, n);
      at::Tensor future_keys;  // causal: true where a key comes after the block's query; the same for every head
      if (options.causal) {
        const at::TensorOptions index_options = at::TensorOptions().dtype(at::kLong).device(scores.device());
        future_keys = at::arange(keys, index_options).unsqueeze(0) > at::arange(begin, begin + n, index_options).unsqueeze(1);
      }
      for (std::int64_t h = 0; h < heads; ++h) {
        const std::int64_t g = b * heads + h;
        // The scale is the product's alpha, as diffusers' baddbmm applies it: the GEMM scales its sums before
        // rounding them once, which in bfloat16 differs from scaling q or the scores separately.
        at::addmm_out(scores, scores, qs.select(0, g).narrow(0, begin, n), ks.select(0, g).t(), /*beta=*/0,
                      /*alpha=*/options.scale);
        if (mask.defined()) scores.add_(mask.select(0, b).select(0, h).narrow(0, begin, n));
        if (future_keys.defined()) scores.masked_fill_(future_keys, -std::numeric_limits<float>::infinity());
        at::Tensor probs = float_softmax ? float_block.narrow(0, 0, n).copy_(scores) : scores;
        at::_softmax_out(probs, probs, -1, /*half_to_float=*/false);
        if (head_sum.defined()) head_sum.select(0, b).narrow(0, begin, n).add_(probs);
        if (float_softmax) scores.copy_(probs);
        at::Tensor block_out = out.select(0, g).narrow(0, begin, n);
        if (scores.scalar_type() == vs.scalar_type()) {
          at::mm_out(block_out, scores, vs.select(0, g));
        } else {
          block_out.copy_(at::mm(scores.to(vs.scalar_type()), vs.select(0, g)));
        }
      }
    }
  });
  if (head_sum.defined()) *options.head_mean_probs = head_sum.div_(static_cast<double>(heads)).to(score_type);
  return out.view({batch, heads, queries, value_dim});
}

}  // namespace genzi::nn
