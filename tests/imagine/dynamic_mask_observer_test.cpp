#include "genzi/imagine/dynamic_mask_observer.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::imagine {
namespace {

// One step's captured maps: two layers [1, 16·16, 77] whose token 2 attends to rows/cols [r0, r0 + 4) over a faint
// background, the rest of the tokens uniform.
std::vector<at::Tensor> captured(std::int64_t r0) {
  at::Tensor map = at::full({16, 16}, 1e-3);
  map += at::arange(16, at::kFloat).unsqueeze(1) * 1e-4;
  map.slice(0, r0, r0 + 4).slice(1, r0, r0 + 4).fill_(0.5);
  at::Tensor layer = at::full({1, 256, 77}, 1.0 / 77);
  layer.select(2, 2).copy_(map.flatten().unsqueeze(0));
  return {layer, layer.clone()};
}

TEST(DynamicMaskObserver, UpdatesTheMaskUntilStopThenKeepsIt) {
  DynamicMaskObserver observer({.start = 0, .stop = 3}, {2}, 64, 64);
  const at::Tensor current = at::zeros({64, 64});
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(observer.wants_attention(i));
    const std::vector<at::Tensor> attention = captured(8);
    const std::optional<at::Tensor> mask = observer.after_step({.index = i, .timestep = 999 - i, .attention = attention, .mask = current});
    ASSERT_TRUE(mask.has_value()) << "step " << i;
    EXPECT_NEAR(mask->mean().item<double>(), 0.3, 0.02);
    EXPECT_EQ((*mask)[40][40].item<float>(), 1.0f);  // inside the attended square, ×4
    EXPECT_EQ((*mask)[1][1].item<float>(), 0.0f);
  }
  EXPECT_FALSE(observer.wants_attention(3));
  const std::vector<at::Tensor> none;
  EXPECT_FALSE(observer.after_step({.index = 3, .timestep = 900, .attention = none, .mask = current}).has_value());
}

TEST(DynamicMaskObserver, StepsBeforeStartOnlyFeedTheAverage) {
  DynamicMaskObserver observer({.start = 1, .stop = 2}, {2}, 32, 32);
  const at::Tensor current = at::zeros({32, 32});
  const std::vector<at::Tensor> first = captured(0), second = captured(10);
  EXPECT_FALSE(observer.after_step({.index = 0, .timestep = 999, .attention = first, .mask = current}).has_value());
  const std::optional<at::Tensor> mask = observer.after_step({.index = 1, .timestep = 950, .attention = second, .mask = current});
  ASSERT_TRUE(mask.has_value());
  EXPECT_EQ((*mask)[2][2].item<float>(), 1.0f);    // step 0's square, still in the 3-step window
  EXPECT_EQ((*mask)[23][23].item<float>(), 1.0f);  // step 1's square
  DynamicMaskObserver gappy({.start = 0, .stop = 10}, {2}, 32, 32);
  gappy.after_step({.index = 0, .timestep = 999, .attention = first, .mask = current});
  test::expect_error([&] { gappy.after_step({.index = 2, .timestep = 900, .attention = second, .mask = current}); },
                     {"skipped"});
}

TEST(DynamicMaskObserver, FindsThePersonsTokensInThePrompt) {
  const auto dir = test::scratch_dir("imagine_human_tokens");
  std::string arguments = "'";  // appended piecewise: GCC 12 misreports "literal" + std::string chains
  arguments += dir.string();
  arguments += "'";
  test::run_oracle("clip_tokenizer_oracle.py", arguments, dir);
  if (HasFatalFailure()) return;
  const nn::ClipTokenizer tokenizer = nn::ClipTokenizer::load(dir / "sd15");
  const std::string prompt = "a woman, sitting on a bench";
  const std::vector<std::int64_t> positions = human_token_positions(tokenizer, prompt);
  ASSERT_FALSE(positions.empty());
  EXPECT_EQ(positions.front(), 2);  // [BOS, a, woman, ...] as the reference's index 2 assumes
  const std::vector<std::size_t> expected = tokenizer.word_positions(prompt, "woman");
  EXPECT_EQ(positions, std::vector<std::int64_t>(expected.begin(), expected.end()));
  test::expect_error([&] { human_token_positions(tokenizer, "a cat on a mat", "imagine.prompt"); },
                     {"imagine.prompt", "no person"});
}

}  // namespace
}  // namespace genzi::imagine
