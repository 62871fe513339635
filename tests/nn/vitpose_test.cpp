#include "genzi/nn/vitpose.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "genzi/core/atomic_file.h"
#include "genzi/core/tensor_io.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

constexpr double kTolerance = 1e-4;

// tests/oracle/vitpose_oracle.py's models and references, generated once per test process.
const fs::path& oracle_dir() {
  static const fs::path dir = [] {
    const fs::path out = test::scratch_dir("nn_vitpose_oracle");
    std::string quoted = "'";
    quoted += out.string();
    quoted += "'";
    test::run_pose_oracle("vitpose_oracle.py", quoted, out);
    return out;
  }();
  return dir;
}

std::map<std::string, at::Tensor> reference(const std::string& model) {
  return load_safetensors(oracle_dir() / model / "reference.safetensors");
}

double max_abs_difference(const at::Tensor& a, const at::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  if (a.sizes() != b.sizes()) return 1e30;
  return (a.to(at::kDouble).cpu() - b.to(at::kDouble).cpu()).abs().max().item<double>();
}

// A copy of an oracle model folder whose config.json is `edit`ed and whose tensors are `change`d.
template <typename EditConfig, typename ChangeTensors>
fs::path broken_copy(const std::string& model, const std::string& name, EditConfig edit, ChangeTensors change) {
  const fs::path source = oracle_dir() / model;
  const fs::path dir = test::scratch_dir(name);
  nlohmann::json config = nlohmann::json::parse(read_file(source / "config.json"));
  edit(config);
  write_file_atomically(dir / "config.json", config.dump(2));
  auto tensors = load_safetensors(source / "model.safetensors");
  change(tensors);
  save_safetensors(dir / "model.safetensors", tensors);
  return dir;
}

TEST(VitPose, SimpleDecoderMatchesTransformers) {
  const auto expected = reference("simple");
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "simple");
  EXPECT_EQ(model.config().backbone.grid_height(), 8);
  EXPECT_EQ(model.config().backbone.output_stage, 3);
  EXPECT_EQ(model.config().num_labels, 5);
  EXPECT_TRUE(model.config().use_simple_decoder);
  const at::Tensor heatmaps = model.heatmaps(expected.at("pixel_values"));
  EXPECT_LT(max_abs_difference(heatmaps, expected.at("heatmaps")), kTolerance);
  // A plain model has no experts to choose: the index is ignored, as transformers ignores it.
  EXPECT_TRUE(at::equal(model.heatmaps(expected.at("pixel_values"), 3), heatmaps));
}

TEST(VitPose, ClassicDecoderMatchesTransformers) {
  const auto expected = reference("classic");
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "classic");
  EXPECT_FALSE(model.config().use_simple_decoder);
  EXPECT_FALSE(model.config().backbone.qkv_bias);
  EXPECT_EQ(model.config().backbone.output_stage, 1);  // out_indices [1] of 2 layers
  EXPECT_LT(max_abs_difference(model.heatmaps(expected.at("pixel_values")), expected.at("heatmaps")), kTolerance);
}

TEST(VitPose, ClassicDecoderRunsInBfloat16) {
  const auto expected = reference("classic");
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "classic", at::kBFloat16);
  const at::Tensor heatmaps = model.heatmaps(expected.at("pixel_values").to(at::kBFloat16));
  EXPECT_EQ(heatmaps.scalar_type(), at::kBFloat16);
  // bfloat16 keeps 8 bits of mantissa: a few per cent of the maps' range.
  const double range = expected.at("heatmaps").abs().max().item<double>();
  EXPECT_LT(max_abs_difference(heatmaps, expected.at("heatmaps")), 0.05 * range);
}

TEST(VitPose, MixtureOfExpertsMatchesTransformersPerDatasetIndex) {
  const auto expected = reference("moe");
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "moe");
  EXPECT_EQ(model.config().backbone.num_experts, 3);
  EXPECT_EQ(model.config().backbone.part_features, 8);
  EXPECT_DOUBLE_EQ(model.config().scale_factor, 2.0);
  const at::Tensor& pixels = expected.at("pixel_values");
  for (std::int64_t index = 0; index < 3; ++index) {
    EXPECT_LT(max_abs_difference(model.heatmaps(pixels, index), expected.at("heatmaps_" + std::to_string(index))),
              kTolerance)
        << "dataset index " << index;
  }
  test::expect_error([&] { model.heatmaps(pixels); }, {"3 experts", "dataset_index", "0 to 2", "COCO"});
  test::expect_error([&] { model.heatmaps(pixels, 3); }, {"out of range", "dataset_index", "0 to 2"});
}

TEST(VitPose, NonSquareInputAndPatchesMatchTransformers) {
  const auto expected = reference("nonsquare");
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "nonsquare");
  const VitPoseBackboneConfig& backbone = model.config().backbone;
  EXPECT_EQ(backbone.image_height, 64);
  EXPECT_EQ(backbone.image_width, 48);
  EXPECT_EQ(backbone.patch_width, 12);
  EXPECT_EQ(backbone.intermediate_size(), 96);
  EXPECT_LT(max_abs_difference(model.heatmaps(expected.at("pixel_values")), expected.at("heatmaps")), kTolerance);
}

TEST(VitPose, RejectsPixelsOfTheWrongSize) {
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "moe");
  test::expect_error([&] { model.heatmaps(at::zeros({1, 3, 48, 64}), 0); },
                     {"pixel_values", "[1, 3, 48, 64]", "[1, 3, 64, 48]"});
}

TEST(VitPose, MetaDeviceChecksNamesAndShapesOnly) {
  const VitPoseForPoseEstimation model = load_vitpose(oracle_dir() / "classic", at::kFloat, at::kMeta);
  EXPECT_EQ(model.config().num_labels, 4);
}

TEST(VitPose, StrictLoadingNamesTheTensor) {
  const fs::path dir = broken_copy(
      "moe", "nn_vitpose_broken", [](nlohmann::json&) {},
      [](std::map<std::string, at::Tensor>& tensors) {
        tensors.erase("backbone.encoder.layer.1.mlp.experts.2.weight");
        tensors["backbone.embeddings.position_embeddings"] = at::zeros({1, 50, 32});
        tensors["head.extra.weight"] = at::zeros({2});
      });
  test::expect_error([&] { load_vitpose(dir); },
                     {"vitpose", "backbone.encoder.layer.1.mlp.experts.2.weight: missing, expected [8, 128]",
                      "backbone.embeddings.position_embeddings: shape [1, 50, 32], expected [1, 49, 32]",
                      "head.extra.weight: unexpected tensor"});
  // The classic head's BatchNorm statistics are checked like any weight.
  const fs::path classic = broken_copy(
      "classic", "nn_vitpose_broken_classic", [](nlohmann::json&) {},
      [](std::map<std::string, at::Tensor>& tensors) { tensors.erase("head.batchnorm2.running_var"); });
  test::expect_error([&] { load_vitpose(classic); }, {"head.batchnorm2.running_var: missing, expected [256]"});
}

TEST(VitPose, ConfigErrorsNameTheField) {
  const auto config_error = [](const std::function<void(nlohmann::json&)>& edit, std::initializer_list<std::string> parts) {
    nlohmann::json json = nlohmann::json::parse(read_file(oracle_dir() / "simple" / "config.json"));
    edit(json);
    test::expect_error([&] { vitpose_config_from_json(JsonConfig("vitpose/config.json", json)); }, parts);
  };
  config_error([](nlohmann::json& j) { j["backbone_config"]["hidden_act"] = "gelu_new"; },
               {"vitpose/config.json", "backbone_config.hidden_act", "gelu_new"});
  config_error([](nlohmann::json& j) { j["backbone_config"]["patch_size"] = {4, 4}; },
               {"backbone_config.patch_size", "padding"});
  config_error([](nlohmann::json& j) { j["backbone_config"]["num_attention_heads"] = 5; },
               {"backbone_config.num_attention_heads", "5"});
  config_error([](nlohmann::json& j) { j["backbone_config"]["out_features"] = {"stage7"}; },
               {"backbone_config.out_features", "stage7"});
  config_error([](nlohmann::json& j) { j["backbone_config"]["model_type"] = "vit"; },
               {"backbone_config.model_type", "vitpose_backbone"});
  config_error(
      [](nlohmann::json& j) {
        j["backbone_config"]["num_experts"] = 2;
        j["backbone_config"]["part_features"] = 32;
      },
      {"backbone_config.part_features", "32"});
  config_error([](nlohmann::json& j) { j["use_timm_backbone"] = true; }, {"use_timm_backbone"});
  config_error([](nlohmann::json& j) { j["num_labels"] = 17; }, {"num_labels", "17", "id2label"});
  config_error([](nlohmann::json& j) { j["use_simple_decoder"] = "yes"; }, {"use_simple_decoder", "true or false"});
}

TEST(VitPose, ConfigDefaultsFollowTransformers) {
  const VitPoseConfig defaults = vitpose_config_from_json(JsonConfig("config.json", nlohmann::json::object()));
  EXPECT_EQ(defaults.backbone.image_height, 256);
  EXPECT_EQ(defaults.backbone.image_width, 192);
  EXPECT_EQ(defaults.backbone.patch_height, 16);
  EXPECT_EQ(defaults.backbone.hidden_size, 768);
  EXPECT_EQ(defaults.backbone.intermediate_size(), 3072);
  EXPECT_EQ(defaults.backbone.num_patches(), 192);
  EXPECT_DOUBLE_EQ(defaults.backbone.layer_norm_eps, 1e-12);
  EXPECT_EQ(defaults.backbone.output_stage, 4);  // VitPoseConfig's default backbone reads stage 4
  EXPECT_EQ(defaults.num_labels, 2);
  EXPECT_TRUE(defaults.use_simple_decoder);
  // A backbone config alone reads its last stage; a negative out_index counts from the end.
  EXPECT_EQ(vitpose_backbone_config_from_json(JsonConfig("config.json", nlohmann::json::object())).output_stage, 12);
  const VitPoseBackboneConfig square = vitpose_backbone_config_from_json(
      JsonConfig("config.json", {{"image_size", 224}, {"patch_size", 14}, {"out_indices", {-2}}}));
  EXPECT_EQ(square.image_width, 224);
  EXPECT_EQ(square.patch_width, 14);
  EXPECT_EQ(square.output_stage, 11);
}

}  // namespace
}  // namespace genzi::nn
