// genzi's blocked attention (nn/attention.h) on the self-attention shapes of SD's UNet at 512², for each score
// budget per thread: the budget sets the query rows per block, and with them how often each head's keys and values
// are packed for the GEMMs against how much of the block's scores stay in cache (bench/README.md).
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>
#include <torch/types.h>

#include <cmath>

#include "genzi/nn/attention.h"

namespace {

// args: batch, heads, tokens (queries = keys), head dim, score budget in KiB.
void BM_SelfAttention(benchmark::State& state) {
  at::set_num_threads(2);
  at::NoGradGuard no_grad;
  at::manual_seed(0);
  const std::int64_t batch = state.range(0), heads = state.range(1), tokens = state.range(2), dim = state.range(3);
  const at::Tensor q = at::randn({batch, heads, tokens, dim}), k = at::randn({batch, heads, tokens, dim}),
                   v = at::randn({batch, heads, tokens, dim});
  const genzi::nn::AttentionOptions options{.scale = 1.0 / std::sqrt(double(dim)),
                                            .max_score_bytes = state.range(4) << 10};
  for (auto _ : state) {
    at::Tensor out = genzi::nn::attention(q, k, v, options);
    benchmark::DoNotOptimize(out.data_ptr());
  }
}

void ShapesOfStableDiffusion(benchmark::internal::Benchmark* b) {
  for (std::int64_t kib : {1024, 2048, 8192, 32768}) {
    b->Args({2, 5, 4096, 64, kib});   // SD2, 64² latents
    b->Args({2, 8, 4096, 40, kib});   // SD1.5, 64²
    b->Args({2, 10, 1024, 64, kib});  // SD2, 32²
  }
  b->ArgNames({"batch", "heads", "tokens", "dim", "score_kib"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_SelfAttention)->Apply(ShapesOfStableDiffusion);

}  // namespace

BENCHMARK_MAIN();
