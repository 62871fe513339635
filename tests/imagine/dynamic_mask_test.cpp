#include "genzi/imagine/dynamic_mask.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "test_errors.h"

namespace genzi::imagine {
namespace {

TEST(DynamicMask, CosineThresholdScheduleRunsFromHighToLowAndReverses) {
  for (const double w : cosine_weights(0.7, 0.7, 25)) EXPECT_DOUBLE_EQ(w, 0.7);
  const std::vector<double> falling = cosine_weights(0.9, 0.5, 4);
  ASSERT_EQ(falling.size(), 4u);
  EXPECT_NEAR(falling[0], 0.9, 1e-12);
  EXPECT_NEAR(falling[1], 0.5 + 0.2 * (1 + std::sqrt(0.5)), 1e-12);
  EXPECT_NEAR(falling[2], 0.7, 1e-12);
  const std::vector<double> rising = cosine_weights(0.5, 0.9, 4);
  EXPECT_EQ(rising, std::vector<double>(falling.rbegin(), falling.rend()));
}

// A 16×16×1 map with one hot square at rows/cols [r0, r0+4) over a faint background rising towards the
// bottom right (softmax maps are never exactly zero; with ties at zero the quantile would be zero too).
at::Tensor blob(std::int64_t r0, std::int64_t c0) {
  const at::Tensor ramp = at::arange(16, at::kFloat) * 1e-3;
  at::Tensor map = (ramp.unsqueeze(1) + ramp.unsqueeze(0)).unsqueeze(-1).contiguous();
  map.slice(0, r0, r0 + 4).slice(1, c0, c0 + 4).fill_(1.0);
  return map;
}

TEST(DynamicMask, MaskCoversTheTopQuantileWhereTheHumanTokenAttends) {
  const std::vector<at::Tensor> steps{blob(6, 6), blob(6, 6), blob(6, 6)};
  const at::Tensor mask = attention_mask(steps, 2, 3, 0.7, 64, 64);
  ASSERT_EQ(mask.sizes(), (std::vector<std::int64_t>{64, 64}));
  const double fraction = mask.mean().item<double>();
  EXPECT_NEAR(fraction, 0.3, 0.02);
  EXPECT_EQ(mask[30][30].item<float>(), 1.0f);  // the blob's centre, ×4
  EXPECT_EQ(mask[2][2].item<float>(), 0.0f);    // the faintest background
}

TEST(DynamicMask, OnlyTheLastStepsOfTheWindowCount) {
  // Step 0 attends to the top-left, steps 1..3 to the bottom-right: after step 3 the window is 1..3.
  const std::vector<at::Tensor> steps{blob(0, 0) * 100, blob(10, 10), blob(10, 10), blob(10, 10)};
  const at::Tensor mask = attention_mask(steps, 3, 3, 0.7, 32, 32);
  EXPECT_EQ(mask[2][2].item<float>(), 0.0f);
  EXPECT_EQ(mask[23][23].item<float>(), 1.0f);
  // After step 2 the window still holds step 0, whose weight dominates.
  EXPECT_EQ(attention_mask(steps, 2, 3, 0.7, 32, 32)[2][2].item<float>(), 1.0f);
}

TEST(DynamicMask, PoolingCountsTheZeroPaddingSoBordersFallBelowTheCentre) {
  const at::Tensor mask = attention_mask({at::ones({16, 16, 2})}, 0, 3, 0.7, 16, 16);
  EXPECT_EQ(mask[0][0].item<float>(), 0.0f);  // 4/9 of the centre's value
  EXPECT_EQ(mask[8][8].item<float>(), 1.0f);
}

TEST(DynamicMask, StepMapKeepsTheConditionalHalfAveragedOverLayers) {
  at::Tensor layer_a = at::zeros({2, 256, 77}), layer_b = at::zeros({2, 256, 77});
  layer_a[1].select(1, 2).fill_(1.0);  // conditional half, token 2
  layer_b[1].select(1, 2).fill_(3.0);
  layer_a[0].fill_(50.0);              // unconditional half: ignored
  const at::Tensor map = step_attention_map({layer_a, layer_b}, {2, 5});
  ASSERT_EQ(map.sizes(), (std::vector<std::int64_t>{16, 16, 2}));
  EXPECT_FLOAT_EQ(map[3][4][0].item<float>(), 2.0f);
  EXPECT_FLOAT_EQ(map[3][4][1].item<float>(), 0.0f);
  test::expect_error([] { step_attention_map({at::zeros({2, 250, 77})}, {2}); }, {"square"});
}

TEST(DynamicMask, TokenIndicesCountFromTheEndWhenNegative) {
  EXPECT_EQ(resolve_token_indices({2, -2}, 8), (std::vector<std::int64_t>{2, 6}));
  test::expect_error([] { resolve_token_indices({9}, 8); }, {"token_indices", "9"});
  test::expect_error([] { resolve_token_indices({}, 8); }, {"token_indices"});
}

TEST(DynamicMask, LatentMaskTakesEveryEighthPixel) {
  at::Tensor mask = at::zeros({64, 64});
  mask[8][8] = 0.6;   // binarised to 1, and sampled: latent (1, 1)
  mask[17][17] = 1;   // between samples: dropped
  mask[24][0] = 0.4;  // below 0.5: 0
  const at::Tensor latent = latent_mask(mask, 8, 8);
  ASSERT_EQ(latent.sizes(), (std::vector<std::int64_t>{1, 1, 8, 8}));
  EXPECT_EQ(latent.sum().item<float>(), 1.0f);
  EXPECT_EQ(latent[0][0][1][1].item<float>(), 1.0f);
}

}  // namespace
}  // namespace genzi::imagine
