#pragma once
// 3×3 convolutions (stride 1, padding 1) in float32 on the CPU by Winograd's minimal filtering F(4×4, 3×3)
// (Lavin and Gray, "Fast Algorithms for Convolutional Neural Networks", 2016): each 4×4 output tile costs 36
// multiplications per channel pair instead of 144. libtorch 1.13 sends every CPU convolution to oneDNN, whose
// Winograd kernels need AVX-512; on AVX2 machines it runs the direct algorithm, and the UNet's and the VAE's 3×3
// convolutions are the largest share of their time (bench/README.md, "Stable Diffusion").
//
// The 36 products become 36 batched GEMMs (OpenBLAS); the input, filter and output transforms run on the intra-op
// threads. The result equals at::conv2d up to float rounding, which is coarser than the direct sum's: the transforms
// scale by up to 25 before the products and by 1/24 after, so the error is about 1e-5 of the output's largest
// magnitude at SD's widths (tests/nn/winograd_conv_test.cpp).
#include <ATen/ATen.h>

#include <cstdint>

namespace genzi::nn {

// Where Conv2d takes the Winograd path, measured on two AVX2 cores (bench/nn/conv_bench.cpp, bench/README.md).
// Below 32² the 36 GEMMs are too narrow and the filter transform (36 floats per filter, every call) costs more
// than it saves; with few input or output channels (the UNet's conv_in and conv_out, the VAE's image-side
// convolutions) the transforms cost more than the products.
struct WinogradThresholds {
  std::int64_t min_side = 32;
  std::int64_t min_channels = 32;  // of both the input and the output
};

// True when the Winograd path computes this convolution: x a float32 CPU tensor [N, C, H, W], `weight`
// [O, C, 3, 3], stride 1, padding 1, no gradient wanted (the path has no backward), and the sizes at least the
// thresholds (the tests pass 1 to force it).
bool winograd_applies(const at::Tensor& x, const at::Tensor& weight, std::int64_t stride, std::int64_t padding,
                      const WinogradThresholds& at_least = {});

// at::conv2d(x, weight, bias, 1, 1) by F(4×4, 3×3). `bias` may be undefined. The caller checks winograd_applies.
at::Tensor winograd_conv3x3(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias);

}  // namespace genzi::nn
