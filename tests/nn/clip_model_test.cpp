#include "genzi/nn/clip_model.h"

#include <gtest/gtest.h>

#include "clip_oracle_outputs.h"
#include "genzi/core/image.h"
#include "test_errors.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

constexpr double kTolerance = 1e-4;

TEST(ClipModel, MatchesTransformersOnTheSamePixels) {
  const auto reference = test::clip_reference("clip/reference.safetensors");
  const ClipModel model = load_clip_model(test::clip_oracle_dir() / "clip", at::kFloat);
  EXPECT_EQ(model.config().vision.image_size, 64);
  EXPECT_EQ(model.config().vision.patch_size, 16);
  EXPECT_EQ(model.config().projection_dim, 24);
  const at::Tensor& ids = reference.at("input_ids");
  const at::Tensor& pixels = reference.at("pixel_values");
  EXPECT_LT(test::max_abs_difference(model.text_model().forward(ids).pooler_output, reference.at("text_pooler_output")),
            kTolerance);
  EXPECT_LT(test::max_abs_difference(model.vision_model().forward(pixels).pooler_output,
                                     reference.at("image_pooler_output")),
            kTolerance);
  EXPECT_LT(test::max_abs_difference(model.text_embeds(ids), reference.at("text_embeds")), kTolerance);
  EXPECT_LT(test::max_abs_difference(model.image_embeds(pixels), reference.at("image_embeds")), kTolerance);
  const ClipLogits logits = model.logits(pixels, ids);
  EXPECT_LT(test::max_abs_difference(logits.logits_per_image, reference.at("logits_per_image")), kTolerance * 100);
  EXPECT_TRUE(at::equal(logits.logits_per_text, logits.logits_per_image.t()));
  EXPECT_NEAR(model.logit_scale().item<double>(), 4.6052, 1e-6);  // the oracle's ln(100), rounded
}

TEST(ClipModel, ClipScoreIsTheMeanCosineOverTheViews) {
  const auto reference = test::clip_reference("clip/reference.safetensors");
  const fs::path dir = test::clip_oracle_dir() / "clip";
  const ClipModel model = load_clip_model(dir, at::kFloat);
  const std::vector<Image8> views{read_image(test::clip_oracle_dir() / "image_landscape.png"),
                                  read_image(test::clip_oracle_dir() / "image_portrait.png")};
  const at::Tensor ids = reference.at("input_ids").slice(0, 0, 1);
  // The reference pixels of rows 0 and 1 are CLIPImageProcessor's for these two images.
  const double expected =
      at::matmul(reference.at("image_embeds").slice(0, 0, 2), reference.at("text_embeds")[0]).mean().item<double>();
  EXPECT_NEAR(clip_score(model, read_clip_image_processor_config(dir), views, ids), expected, kTolerance);
  const at::Tensor cosines = clip_cosine(reference.at("image_embeds"), reference.at("text_embeds"));
  EXPECT_LT(test::max_abs_difference(cosines * 100.0, reference.at("logits_per_image")), 1e-2);
}

TEST(ClipModel, StrictLoadingNamesTheTensor) {
  const fs::path source = test::clip_oracle_dir() / "clip";
  const fs::path dir = test::scratch_dir("nn_clip_model_broken");
  fs::copy_file(source / "config.json", dir / "config.json");
  auto tensors = load_safetensors(source / "model.safetensors");
  tensors.erase("visual_projection.weight");
  tensors["vision_model.embeddings.position_embedding.weight"] = at::zeros({50, 48});
  save_safetensors(dir / "model.safetensors", tensors);
  test::expect_error([&] { load_clip_model(dir, at::kFloat); },
                     {"clip", "visual_projection.weight: missing, expected [24, 48]",
                      "vision_model.embeddings.position_embedding.weight: shape [50, 48], expected [17, 48]"});
}

TEST(ClipModel, ConfigFollowsTransformersClipConfig) {
  const ClipConfig defaults = clip_config_from_json(JsonConfig("config.json", nlohmann::json::object()));
  EXPECT_EQ(defaults.text.hidden_size, 512);
  EXPECT_EQ(defaults.vision.hidden_size, 768);
  EXPECT_EQ(defaults.vision.image_size, 224);
  EXPECT_EQ(defaults.vision.patch_size, 32);
  EXPECT_EQ(defaults.vision.num_positions(), 50);
  EXPECT_EQ(defaults.projection_dim, 512);
  EXPECT_DOUBLE_EQ(defaults.logit_scale_init_value, 2.6592);
  // Older exports carry *_config_dict, which transformers lets win over *_config.
  const ClipConfig old = clip_config_from_json(JsonConfig(
      "config.json", {{"text_config", {{"hidden_size", 64}}}, {"text_config_dict", {{"hidden_size", 256}}},
                      {"vision_config", {{"patch_size", 16}}}}));
  EXPECT_EQ(old.text.hidden_size, 256);
  EXPECT_EQ(old.vision.patch_size, 16);
  test::expect_error(
      [] { clip_config_from_json(JsonConfig("config.json", {{"vision_config", {{"hidden_act", "tanh"}}}})); },
      {"config.json", "vision_config.hidden_act", "tanh"});
}

TEST(ClipModel, RejectsPixelsOfTheWrongSize) {
  const ClipModel model = load_clip_model(test::clip_oracle_dir() / "clip", at::kFloat);
  test::expect_error([&] { model.image_embeds(at::zeros({1, 3, 224, 224})); },
                     {"pixel_values", "[1, 3, 224, 224]", "[1, 3, 64, 64]"});
}

}  // namespace
}  // namespace genzi::nn
