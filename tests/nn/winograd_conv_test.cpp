#include "genzi/nn/winograd_conv.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/types.h>

#include <vector>

namespace genzi::nn {
namespace {

// F(4×4, 3×3) in float32 rounds worse than the direct sum: its transforms scale values by up to 25 (Bᵀ's 4 and 5,
// twice) before the products and by 1/24 after. The error grows with the channels summed; relative to the output's
// largest magnitude it stays near 1e-5 at SD's widths, against about 1e-7 for the direct convolution.
constexpr double kTolerance = 2e-5;

// The largest difference to libtorch's direct convolution, relative to the output's largest magnitude.
double relative_error(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias) {
  const at::Tensor expected = at::conv2d(x, weight, bias, 1, 1);
  const at::Tensor got = winograd_conv3x3(x, weight, bias);
  EXPECT_EQ(got.sizes(), expected.sizes());
  return (got - expected).abs().max().item<double>() / expected.abs().max().item<double>();
}

// Sides that are multiples of the 4×4 tile and sides that are not (the last tiles are cropped, the patches
// zero-padded), one and two images, with and without a bias, and more channels than fit one chunk of tiles.
TEST(WinogradConv, MatchesTheDirectConvolution) {
  at::manual_seed(11);
  struct Shape {
    std::int64_t batch, channels, outputs, height, width;
  };
  for (const Shape s : std::vector<Shape>{{1, 1, 1, 4, 4}, {2, 3, 5, 7, 9}, {1, 8, 16, 16, 16}, {2, 16, 8, 13, 6},
                                          {1, 4, 4, 1, 1}, {2, 64, 96, 24, 20}}) {
    const at::Tensor x = at::randn({s.batch, s.channels, s.height, s.width});
    const at::Tensor weight = at::randn({s.outputs, s.channels, 3, 3});
    const at::Tensor bias = at::randn({s.outputs});
    EXPECT_LT(relative_error(x, weight, bias), kTolerance) << s.channels << "x" << s.height << "x" << s.width;
    EXPECT_LT(relative_error(x, weight, at::Tensor()), kTolerance) << s.channels << "x" << s.height << "x" << s.width;
  }
}

// A convolution that sums SD's largest width (1280 channels), on two threads.
TEST(WinogradConv, WideSumsOnTwoThreads) {
  const int threads = at::get_num_threads();
  at::set_num_threads(2);
  at::manual_seed(12);
  const at::Tensor x = at::randn({2, 1280, 8, 8});
  const at::Tensor weight = at::randn({64, 1280, 3, 3}) * 0.02;
  EXPECT_LT(relative_error(x, weight, at::randn({64})), kTolerance);
  // A non-contiguous input (a channel slice) is read as its values.
  const at::Tensor wide = at::randn({1, 40, 17, 17});
  const at::Tensor sliced = wide.slice(1, 0, 40, 2);
  EXPECT_LT(relative_error(sliced, at::randn({6, 20, 3, 3}), at::Tensor()), kTolerance);
  at::set_num_threads(threads);
}

TEST(WinogradConv, AppliesOnlyWhereItComputesTheSameConvolution) {
  const at::Tensor x = at::randn({1, 32, 32, 32}), weight = at::randn({32, 32, 3, 3});
  const WinogradThresholds any{.min_side = 1, .min_channels = 1};
  EXPECT_TRUE(winograd_applies(x, weight, 1, 1));
  EXPECT_FALSE(winograd_applies(x.slice(2, 0, 31), weight, 1, 1));                 // smaller than where it pays
  EXPECT_FALSE(winograd_applies(x.slice(1, 0, 9), weight.slice(1, 0, 9), 1, 1));    // few input channels
  EXPECT_FALSE(winograd_applies(x, weight.slice(0, 0, 4), 1, 1));                   // few output channels
  EXPECT_TRUE(winograd_applies(x.slice(2, 0, 5), weight.slice(0, 0, 4), 1, 1, any));
  EXPECT_FALSE(winograd_applies(x, weight, 2, 1, any));  // strided (the downsamplers)
  EXPECT_FALSE(winograd_applies(x, weight, 1, 0, any));
  EXPECT_FALSE(winograd_applies(x, at::randn({32, 32, 1, 1}), 1, 0, any));
  EXPECT_FALSE(winograd_applies(x.to(at::kBFloat16), weight.to(at::kBFloat16), 1, 1, any));
  EXPECT_FALSE(winograd_applies(x.to(at::kDouble), weight.to(at::kDouble), 1, 1, any));
  const at::Tensor learnable = weight.clone().requires_grad_(true);
  EXPECT_FALSE(winograd_applies(x, learnable, 1, 1, any));  // it has no backward
  {
    at::NoGradGuard no_grad;
    EXPECT_TRUE(winograd_applies(x, learnable, 1, 1, any));
  }
}

}  // namespace
}  // namespace genzi::nn
