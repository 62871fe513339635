#include "genzi/imagine/diffusion_inpainter.h"

#include <gtest/gtest.h>

#include "genzi/imagine/inpaint_masks.h"
#include "test_errors.h"
#include "tiny_inpaint_pipeline.h"

namespace genzi::imagine {
namespace {

// Counts the draws, so the tests see the reference's draw order (§4.7): initial latents, first encoding, then
// one per mask change.
class CountingNoise : public nn::NoiseSource {
 public:
  explicit CountingNoise(std::uint64_t seed) : inner_(seed) {}
  at::Tensor next(at::IntArrayRef shape) override {
    ++draws;
    return inner_.next(shape);
  }
  int draws = 0;

 private:
  nn::SeededNoise inner_;
};

Image8 test_view(int side) {
  Image8 image(side, side, 3);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = std::uint8_t((x * 7 + y * 3 + c * 50) % 256);
  return image;
}

DiffusionInpaintSettings tiny_settings() {
  DiffusionInpaintSettings settings;
  settings.steps = 6;
  settings.dynamic.stop = 3;
  settings.attention_side = test::kTinyAttentionSide;
  return settings;
}

int painted(const Image8& mask) {
  int n = 0;
  for (std::size_t i = 0; i < mask.data.size(); i += std::size_t(mask.channels)) n += mask.data[i] == 255;
  return n;
}

TEST(DiffusionInpainter, DynamicMasksFollowTheReferenceSchedule) {
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(test::tiny_inpaint_pipeline());
  const DiffusionInpainter inpainter(pipeline, tiny_settings());
  CountingNoise noise(1);
  int progress_calls = 0;
  const InpaintedView view =
      inpainter.dynamic(test_view(64), test::kTinyPipelinePrompt, "blurry", noise, [&](int, int) { ++progress_calls; });
  EXPECT_EQ(progress_calls, 6);
  EXPECT_EQ(noise.draws, 2 + 3);  // the mask changes after steps 0, 1 and 2, then freezes
  const std::vector<std::size_t> woman = pipeline.tokenizer().word_positions(test::kTinyPipelinePrompt, "woman");
  EXPECT_EQ(view.token_positions, std::vector<std::int64_t>(woman.begin(), woman.end()));
  ASSERT_EQ(view.image.width, 64);
  ASSERT_EQ(view.image.channels, 3);
  // Recorded steps 0 and 5: step 0 paints nothing; step 5 paints the frozen mask of step 2.
  ASSERT_EQ(view.step_masks.size(), 2u);
  EXPECT_EQ(view.step_masks[0].first, 0);
  EXPECT_EQ(painted(view.step_masks[0].second), 0);
  EXPECT_EQ(view.step_masks[1].first, 5);
  EXPECT_EQ(view.step_masks[1].second.data, latent_mask_image(mask_tensor(view.mask), 8).data);
  // The 0.7 quantile keeps about the top 30 % of the upsampled attention (ties may add a few pixels).
  const double fraction = painted(view.mask) / 4096.0;
  EXPECT_GT(fraction, 0.25);
  EXPECT_LT(fraction, 0.45);
}

TEST(DiffusionInpainter, IsDeterministicForASeed) {
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(test::tiny_inpaint_pipeline());
  DiffusionInpaintSettings settings = tiny_settings();
  settings.steps = 3;
  const DiffusionInpainter inpainter(pipeline, settings);
  nn::SeededNoise a(7), b(7), c(8);
  const Image8 view = test_view(64);
  const InpaintedView first = inpainter.dynamic(view, test::kTinyPipelinePrompt, "", a);
  EXPECT_EQ(first.image.data, inpainter.dynamic(view, test::kTinyPipelinePrompt, "", b).image.data);
  EXPECT_NE(first.image.data, inpainter.dynamic(view, test::kTinyPipelinePrompt, "", c).image.data);
}

TEST(DiffusionInpainter, AFixedMaskStaysFixed) {
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(test::tiny_inpaint_pipeline());
  DiffusionInpaintSettings settings = tiny_settings();
  settings.record_mask_every = 2;
  const DiffusionInpainter inpainter(pipeline, settings);
  Image8 mask(64, 64, 1);
  for (int y = 16; y < 48; ++y)
    for (int x = 20; x < 40; ++x) mask.at(x, y) = 200;
  CountingNoise noise(3);
  const InpaintedView view = inpainter.masked(test_view(64), mask, test::kTinyPipelinePrompt, "", noise);
  EXPECT_EQ(noise.draws, 2);
  EXPECT_EQ(painted(view.mask), 32 * 20);
  ASSERT_EQ(view.step_masks.size(), 3u);  // steps 0, 2, 4
  for (const auto& [step, image] : view.step_masks) EXPECT_EQ(image.data, view.step_masks[0].second.data) << step;
  EXPECT_TRUE(view.token_positions.empty());
}

TEST(DiffusionInpainter, TokenIndicesOverrideTheWordsAndBadInputIsNamed) {
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(test::tiny_inpaint_pipeline());
  DiffusionInpaintSettings settings = tiny_settings();
  settings.token_indices = {2, -2};
  const DiffusionInpainter with_indices(pipeline, settings);
  const auto n_tokens = std::int64_t(pipeline.tokenizer().encode("a man waving").size()) + 2;
  EXPECT_EQ(with_indices.token_positions("a man waving"), (std::vector<std::int64_t>{2, n_tokens - 2}));

  const DiffusionInpainter inpainter(pipeline, tiny_settings());
  nn::SeededNoise noise(1);
  test::expect_error([&] { inpainter.dynamic(test_view(64), "an empty chair", "", noise); }, {"prompt", "person"});
  test::expect_error([&] { inpainter.dynamic(test_view(60), test::kTinyPipelinePrompt, "", noise); },
                     {"image", "60x60", "multiples of 8"});
  Image8 wide(128, 64, 3);
  test::expect_error([&] { inpainter.dynamic(wide, test::kTinyPipelinePrompt, "", noise); }, {"square"});
  test::expect_error([&] { inpainter.masked(test_view(64), Image8(32, 32, 1), "a woman", "", noise); },
                     {"mask", "32x32", "64x64"});
}

}  // namespace
}  // namespace genzi::imagine
