// The 3×3 convolutions of SD's UNet (batch 2, 64² latents) and VAE (one 512² image), by libtorch's direct
// convolution (oneDNN) and by genzi's Winograd F(4×4, 3×3) (nn/winograd_conv.h). Two threads, as the other
// Stable Diffusion figures; the ratio of each pair decides where the Winograd path pays (bench/README.md).
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <benchmark/benchmark.h>
#include <torch/types.h>

#include "genzi/nn/winograd_conv.h"

namespace {

// args: batch, channels in, channels out, side; the last argument picks the algorithm (0 direct, 1 Winograd).
void BM_Conv3x3(benchmark::State& state) {
  at::set_num_threads(2);
  at::NoGradGuard no_grad;
  at::manual_seed(0);
  const at::Tensor x = at::randn({state.range(0), state.range(1), state.range(3), state.range(3)});
  const at::Tensor weight = at::randn({state.range(2), state.range(1), 3, 3}) * 0.02;
  const at::Tensor bias = at::randn({state.range(2)});
  const bool winograd = state.range(4) == 1;
  for (auto _ : state) {
    at::Tensor y = winograd ? genzi::nn::winograd_conv3x3(x, weight, bias) : at::conv2d(x, weight, bias, 1, 1);
    benchmark::DoNotOptimize(y.data_ptr());
  }
}

void ShapesOfStableDiffusion(benchmark::internal::Benchmark* b) {
  for (int algorithm : {0, 1}) {
    // UNet: the resnet convolutions of every level, and the concatenated skips of the up blocks.
    b->Args({2, 320, 320, 64, algorithm})->Args({2, 960, 320, 64, algorithm})->Args({2, 640, 640, 32, algorithm});
    b->Args({2, 1920, 640, 32, algorithm})->Args({2, 1280, 1280, 16, algorithm})->Args({2, 2560, 1280, 16, algorithm});
    // The upsamplers' convolutions run at the next level's side with this level's width.
    b->Args({2, 1280, 1280, 32, algorithm})->Args({2, 640, 640, 64, algorithm});
    b->Args({2, 1280, 1280, 8, algorithm});
    // The few-channel ends: the UNet's conv_in and conv_out, the VAE's image-side convolutions.
    b->Args({2, 9, 320, 64, algorithm})->Args({2, 320, 4, 64, algorithm});
    b->Args({1, 3, 128, 512, algorithm})->Args({1, 128, 3, 512, algorithm});
    // VAE decoder: 512 channels at 64² and 128², 256 at 256², 128 at 512².
    b->Args({1, 512, 512, 64, algorithm})->Args({1, 512, 512, 128, algorithm})->Args({1, 256, 256, 256, algorithm});
    b->Args({1, 128, 128, 512, algorithm});
  }
  b->ArgNames({"batch", "in", "out", "side", "winograd"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_Conv3x3)->Apply(ShapesOfStableDiffusion);

}  // namespace

BENCHMARK_MAIN();
