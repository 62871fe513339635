#include "genzi/imagine/diffusion_source.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/imagine/inpaint_masks.h"
#include "test_errors.h"
#include "test_paths.h"
#include "tiny_inpaint_pipeline.h"

namespace genzi::imagine {
namespace {

TEST(DiffusionPrompts, AreComposedAsTheReferenceJoinsThem) {
  EXPECT_EQ(compose_prompt("a woman", "sitting on a bench", "full body"), "a woman, sitting on a bench, full body");
  EXPECT_EQ(compose_prompt(" a man ", "lying on the bed", "  "), "a man, lying on the bed");
  EXPECT_EQ(compose_prompt("", "a woman reading", ""), "a woman reading");
  EXPECT_EQ(compose_negative("", "blurry, cropped"), ", blurry, cropped");  // the reference's join keeps the empty part
  EXPECT_EQ(compose_negative("two people", ""), "two people, ");
  EXPECT_EQ(clip_prompt("a woman", "sitting on a bench"), "a woman, sitting on a bench");
  EXPECT_EQ(clip_prompt("", "sitting"), "sitting");
  const auto file = test::scratch_dir("imagine_negative_prompts") / "negative_prompts.txt";
  write_file_atomically(file, "  blurry \n\n cropped, out of frame\r\n\t\nlow quality");
  EXPECT_EQ(read_negative_prompts(file), "blurry, cropped, out of frame, low quality");
  test::expect_error([&] { read_negative_prompts(file.parent_path() / "missing.txt"); }, {"missing.txt"});
}

TEST(DiffusionSourceOptions, ComeFromTheConfig) {
  Config config = Config::defaults();
  config.set("imagine.diffusion.token_indices", "[2, -1]");
  config.set("imagine.diffusion.steps", "12");
  const DiffusionSourceOptions options = DiffusionSourceOptions::from_config(config);
  EXPECT_EQ(options.prompts.prefix, "a woman");
  EXPECT_EQ(options.settings.steps, 12);
  EXPECT_EQ(options.settings.dynamic.stop, 25);
  EXPECT_EQ(options.settings.token_indices, (std::vector<std::int64_t>{2, -1}));
  config.set("imagine.diffusion.token_indices", "[1.5]");
  test::expect_error([&] { DiffusionSourceOptions::from_config(config); }, {"imagine.diffusion.token_indices"});
}

views::View view_with_id(int id) {
  views::View view;
  view.id = id;
  return view;
}

Image8 test_view(int side, int shift) {
  Image8 image(side, side, 3);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::uint8_t((i * 13 + std::size_t(shift)) % 256);
  return image;
}

DiffusionSourceOptions tiny_options() {
  DiffusionSourceOptions options;
  options.prompts = {.prefix = "a woman", .suffix = "photo", .negative = "", .global_negatives = "blurry"};
  options.settings.steps = 3;
  options.settings.dynamic.stop = 2;
  options.settings.attention_side = test::kTinyAttentionSide;
  return options;
}

TEST(DiffusionSource, InpaintsViewsInTheReferenceDrawOrder) {
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(test::tiny_inpaint_pipeline());
  DiffusionSource source(pipeline, tiny_options(), {{"folder", "tiny"}});
  views::ViewSet set;
  set.views = {view_with_id(0), view_with_id(1)};
  const std::vector<Image8> renders{test_view(64, 0), test_view(64, 77)};
  ImagineRequest request{.views = &set, .view_images = &renders, .prompt = "sitting on a chair", .stage = 0,
                         .count = 2, .seed = 5};
  const std::vector<Hypothesis> hypotheses = source.imagine(request);
  ASSERT_EQ(hypotheses.size(), 2u);
  for (const Hypothesis& h : hypotheses) {
    ASSERT_EQ(h.views.size(), 2u);
    EXPECT_EQ(h.views[1].view, 1);
    EXPECT_FALSE(h.views[0].keypoints.has_value());
    EXPECT_EQ(h.views[0].step_masks.size(), 1u);  // step 0 of 3
  }
  // The same draws by hand: view 0's two inpaintings, then view 1's, from one generator.
  const DiffusionInpainter inpainter(pipeline, tiny_options().settings);
  nn::SeededNoise noise(5);
  const std::string prompt = "a woman, sitting on a chair, photo";
  const std::string negative = ", blurry";
  EXPECT_EQ(hypotheses[0].views[0].image.data, inpainter.dynamic(renders[0], prompt, negative, noise).image.data);
  EXPECT_EQ(hypotheses[1].views[0].image.data, inpainter.dynamic(renders[0], prompt, negative, noise).image.data);
  EXPECT_EQ(hypotheses[0].views[1].image.data, inpainter.dynamic(renders[1], prompt, negative, noise).image.data);
  const nlohmann::json description = source.describe();
  EXPECT_EQ(description["mode"], "diffusion");
  EXPECT_EQ(description["negative_prompt"], negative);
}

TEST(DiffusionSource, RefinementPaintsInsideThePriorMasks) {
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(test::tiny_inpaint_pipeline());
  DiffusionSource source(pipeline, tiny_options(), {});
  views::ViewSet set;
  set.views = {view_with_id(3)};
  const std::vector<Image8> renders{test_view(64, 1)};
  Image8 mask(64, 64, 1);
  for (int y = 8; y < 40; ++y)
    for (int x = 16; x < 32; ++x) mask.at(x, y) = 255;
  const std::vector<Image8> masks{mask};
  ImagineRequest request{.views = &set, .view_images = &renders, .prompt = "a man, sitting", .stage = 1, .count = 1,
                         .prior_masks = &masks, .seed = 2};
  const std::vector<Hypothesis> hypotheses = source.imagine(request);
  ASSERT_EQ(hypotheses.size(), 1u);
  EXPECT_EQ(hypotheses[0].views[0].view, 3);
  EXPECT_EQ(hypotheses[0].views[0].mask.data, mask.data);
  const std::vector<Image8> wrong{mask, mask};
  request.prior_masks = &wrong;
  test::expect_error([&] { source.imagine(request); }, {"prior_masks", "2"});
}

}  // namespace
}  // namespace genzi::imagine
