#include "genzi/nn/model_check.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/tensor_io.h"
#include "test_command.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// The tiny real folders the other parity tests use, made once: diffusers' UNets and VAEs, transformers' CLIP
// models and a CLIP tokenizer folder.
const fs::path& oracle_folders() {
  static const fs::path dir = test::scratch_dir("nn_model_check_oracles");
  static bool made = false;
  if (!made) {
    test::run_oracle("unet_oracle.py", "--out '" + (dir / "unet").string() + "'", dir);
    test::run_oracle("vae_oracle.py", "make --out '" + (dir / "vae").string() + "'", dir);
    test::run_oracle("clip_oracle.py", "'" + (dir / "clip").string() + "'", dir);
    test::run_oracle("clip_tokenizer_oracle.py", "'" + (dir / "tokenizer").string() + "'", dir);
    made = !::testing::Test::HasFatalFailure();
  }
  return dir;
}

void copy_folder(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

void write_json(const fs::path& path, const json& value) { write_file_atomically(path, value.dump(2)); }
json read_json(const fs::path& path) { return json::parse(read_file(path)); }

// An SD-inpainting-shaped pipeline assembled from the oracle folders that fit together: the SD2-style UNet
// (cross_attention_dim 32, 9 input channels) conditioned by the 32-wide SD1.5-style text encoder, and a
// 4-latent-channel VAE. The safety checker and feature extractor are listed without folders, as genzi skips them.
fs::path make_pipeline(const std::string& name) {
  const fs::path& oracles = oracle_folders();
  const fs::path root = test::scratch_dir("nn_model_check_" + name);
  copy_folder(oracles / "tokenizer/sd15", root / "tokenizer");
  copy_folder(oracles / "clip/text_sd15", root / "text_encoder");
  copy_folder(oracles / "unet/sd2", root / "unet");
  copy_folder(oracles / "vae/two_blocks/vae", root / "vae");
  fs::create_directories(root / "scheduler");
  write_json(root / "scheduler/scheduler_config.json",
             {{"_class_name", "PNDMScheduler"}, {"beta_start", 0.00085}, {"beta_end", 0.012},
              {"beta_schedule", "scaled_linear"}, {"num_train_timesteps", 1000}, {"set_alpha_to_one", false},
              {"skip_prk_steps", true}, {"steps_offset", 1}, {"clip_sample", false}});
  write_json(root / "model_index.json",
             {{"_class_name", "StableDiffusionInpaintPipeline"},
              {"_diffusers_version", "0.21.4"},
              {"feature_extractor", {"transformers", "CLIPImageProcessor"}},
              {"safety_checker", {"stable_diffusion", "StableDiffusionSafetyChecker"}},
              {"requires_safety_checker", false},
              {"scheduler", {"diffusers", "PNDMScheduler"}},
              {"text_encoder", {"transformers", "CLIPTextModel"}},
              {"tokenizer", {"transformers", "CLIPTokenizer"}},
              {"unet", {"diffusers", "UNet2DConditionModel"}},
              {"vae", {"diffusers", "AutoencoderKL"}}});
  return root;
}

const ComponentCheck* component(const ModelCheckReport& report, const std::string& name) {
  for (const ComponentCheck& c : report.components)
    if (c.name == name) return &c;
  return nullptr;
}

std::string all_problems(const ModelCheckReport& report) {
  std::string text;
  for (const std::string& p : report.problems) text += p + "\n";
  for (const ComponentCheck& c : report.components)
    for (const std::string& p : c.problems) text += c.name + ": " + p + "\n";
  return text;
}

void run_models(std::vector<std::string> args) { test::run_command(add_models_command, "models", std::move(args)); }

TEST(ModelCheck, GoodPipelineReportsEveryComponentOk) {
  const fs::path root = make_pipeline("good");
  const ModelCheckReport report = check_model_folder(root);
  EXPECT_TRUE(report.ok()) << format_report(report);
  EXPECT_EQ(report.layout, "pipeline");
  EXPECT_EQ(report.kind, "SD inpainting (other)");  // tiny widths: neither SD1.5's 768 nor SD2's 1024
  std::vector<std::string> names;
  for (const ComponentCheck& c : report.components) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"tokenizer", "text_encoder", "unet", "vae", "scheduler"}));
  EXPECT_EQ(report.ignored, (std::vector<std::string>{"feature_extractor (CLIPImageProcessor)",
                                                      "safety_checker (StableDiffusionSafetyChecker)"}));
  const ComponentCheck* unet = component(report, "unet");
  ASSERT_NE(unet, nullptr);
  EXPECT_EQ(unet->dtypes.count("F32"), 1u);
  EXPECT_EQ(unet->weight_files, (std::vector<fs::path>{root / "unet/diffusion_pytorch_model.safetensors"}));
  // The parameter count is the stored float elements: the sum over the checkpoint's tensors.
  std::int64_t elements = 0;
  for (const auto& [name, tensor] : load_safetensors(root / "unet/diffusion_pytorch_model.safetensors"))
    elements += tensor.numel();
  EXPECT_EQ(unet->parameters, elements);
  // text_encoder: position_ids (int64) is a buffer the loader ignores, not a refused integer tensor.
  EXPECT_TRUE(component(report, "text_encoder")->ok());
  const std::string text = format_report(report);
  EXPECT_NE(text.find("unet [UNet2DConditionModel]: ok"), std::string::npos) << text;
  EXPECT_NE(text.find("safety_checker (StableDiffusionSafetyChecker): ignored"), std::string::npos) << text;
  EXPECT_TRUE(text.ends_with("OK\n")) << text;

  const fs::path json_file = root.parent_path() / (root.filename().string() + "_report.json");
  EXPECT_NO_THROW(run_models({"check", root.string(), "--json", json_file.string()}));
  const json written = read_json(json_file);
  EXPECT_TRUE(written.at("ok").get<bool>());
  EXPECT_EQ(written.at("components").size(), 5u);
  EXPECT_EQ(written.at("components")[2].at("name"), "unet");
  EXPECT_EQ(written.at("components")[2].at("parameters").get<std::int64_t>(), elements);
}

TEST(ModelCheck, UnetFolderWithBrokenTensorsNamesThemAndFails) {
  const fs::path dir = test::scratch_dir("nn_model_check_broken_unet") / "unet";
  copy_folder(oracle_folders() / "unet/sd15", dir);
  const fs::path file = dir / "diffusion_pytorch_model.safetensors";
  std::map<std::string, at::Tensor> tensors = load_safetensors(file);
  ASSERT_EQ(tensors.erase("conv_out.bias"), 1u);
  tensors["conv_in.weight"] = tensors.at("conv_in.weight").narrow(1, 0, 4).contiguous();  // [32, 4, 3, 3]
  tensors["time_embedding.linear_1.bias"] = tensors.at("time_embedding.linear_1.bias").to(at::kInt);
  save_safetensors(file, tensors);

  const ModelCheckReport report = check_model_folder(dir);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.layout, "model");
  EXPECT_EQ(report.kind, "UNet2DConditionModel (SD inpainting (other))");
  const std::string problems = all_problems(report);
  EXPECT_NE(problems.find("conv_out.bias: missing, expected [4]"), std::string::npos) << problems;
  EXPECT_NE(problems.find("conv_in.weight: shape [32, 4, 3, 3], expected [32, 9, 3, 3]"), std::string::npos) << problems;
  EXPECT_NE(problems.find("time_embedding.linear_1.bias: stored as I32, expected a float dtype"), std::string::npos)
      << problems;
  EXPECT_EQ(component(report, "unet")->dtypes.at("I32"), 1);
  EXPECT_TRUE(format_report(report).ends_with("FAILED: 2 problems\n")) << format_report(report);  // weights + dtype

  const fs::path json_file = dir.parent_path() / "report.json";
  test::expect_error([&] { run_models({"check", dir.string(), "--json", json_file.string()}); },
                     {"problems", dir.string()});
  const json written = read_json(json_file);
  EXPECT_FALSE(written.at("ok").get<bool>());
  EXPECT_NE(written.at("components")[0].at("problems")[1].get<std::string>().find("conv_out.bias"), std::string::npos);
}

TEST(ModelCheck, ClipModelFolderIsIdentified) {
  const ModelCheckReport tiny = check_model_folder(oracle_folders() / "clip/clip");
  EXPECT_TRUE(tiny.ok()) << format_report(tiny);
  EXPECT_EQ(tiny.kind, "CLIPModel (other)");
  ASSERT_EQ(tiny.components.size(), 1u);
  EXPECT_EQ(tiny.components[0].model, "CLIPModel");

  // A config with ViT-B/32's vision tower names the model from the config alone, and the tiny weights then
  // fail the shape checks (nothing is allocated: the network is built on the meta device).
  const fs::path dir = test::scratch_dir("nn_model_check_vit_b32") / "clip";
  copy_folder(oracle_folders() / "clip/clip", dir);
  json config = read_json(dir / "config.json");
  config["projection_dim"] = 512;
  config["vision_config"]["hidden_size"] = 768;
  config["vision_config"]["intermediate_size"] = 3072;
  config["vision_config"]["num_attention_heads"] = 12;
  config["vision_config"]["patch_size"] = 32;
  config["vision_config"]["image_size"] = 224;
  write_json(dir / "config.json", config);
  const ModelCheckReport vit = check_model_folder(dir);
  EXPECT_EQ(vit.kind, "CLIP ViT-B/32");
  EXPECT_FALSE(vit.ok());
  EXPECT_NE(all_problems(vit).find("vision_model.embeddings.patch_embedding.weight: shape [48, 3, 16, 16], expected [768, 3, 32, 32]"), std::string::npos) << all_problems(vit);

  const ModelCheckReport text = check_model_folder(oracle_folders() / "clip/text_sd15");
  EXPECT_TRUE(text.ok()) << format_report(text);
  EXPECT_EQ(text.kind, "CLIPTextModel");
}

// tests/oracle/vitpose_oracle.py's tiny VitPoseForPoseEstimation folders (the pose venv's transformers).
const fs::path& vitpose_folders() {
  static const fs::path dir = test::scratch_dir("nn_model_check_vitpose");
  static bool made = false;
  if (!made) {
    test::run_pose_oracle("vitpose_oracle.py", "'" + dir.string() + "'", dir);
    made = !::testing::Test::HasFatalFailure();
  }
  return dir;
}

TEST(ModelCheck, VitPoseFoldersAreIdentified) {
  // The classic head stores BatchNorm's integer num_batches_tracked, which is not a refused dtype.
  const ModelCheckReport classic = check_model_folder(vitpose_folders() / "classic");
  EXPECT_TRUE(classic.ok()) << format_report(classic);
  EXPECT_EQ(classic.kind, "ViTPose (other)");
  ASSERT_EQ(classic.components.size(), 1u);
  EXPECT_EQ(classic.components[0].model, "VitPoseForPoseEstimation");
  EXPECT_NE(format_report(classic).find("4 keypoints, classic decoder"), std::string::npos) << format_report(classic);

  const ModelCheckReport moe = check_model_folder(vitpose_folders() / "moe");
  EXPECT_TRUE(moe.ok()) << format_report(moe);
  EXPECT_EQ(moe.kind, "ViTPose+ (other)");
  EXPECT_NE(format_report(moe).find("3 experts (part_features 8): pose estimation takes a dataset index 0 to 2"),
            std::string::npos)
      << format_report(moe);

  // ViT-B's width names the size from the config alone; the tiny weights then fail the shape checks.
  const fs::path dir = test::scratch_dir("nn_model_check_vitpose_b") / "simple";
  copy_folder(vitpose_folders() / "simple", dir);
  json config = read_json(dir / "config.json");
  config["backbone_config"]["hidden_size"] = 768;
  config["backbone_config"]["num_attention_heads"] = 12;
  write_json(dir / "config.json", config);
  const ModelCheckReport base = check_model_folder(dir);
  EXPECT_EQ(base.kind, "ViTPose-B");
  EXPECT_FALSE(base.ok());
  EXPECT_NE(all_problems(base).find(
                "backbone.embeddings.patch_embeddings.projection.weight: shape [32, 3, 8, 8], expected [768, 3, 8, 8]"),
            std::string::npos)
      << all_problems(base);
}

TEST(ModelCheck, MissingComponentsAreReportedAndTheOthersStillChecked) {
  const fs::path root = make_pipeline("missing");
  fs::remove_all(root / "vae");
  json index = read_json(root / "model_index.json");
  index.erase("text_encoder");
  write_json(root / "model_index.json", index);
  const ModelCheckReport report = check_model_folder(root);
  EXPECT_FALSE(report.ok());
  const std::string problems = all_problems(report);
  EXPECT_NE(problems.find("component vae missing: no folder"), std::string::npos) << problems;
  EXPECT_NE(problems.find("component text_encoder missing"), std::string::npos) << problems;
  ASSERT_NE(component(report, "unet"), nullptr);
  EXPECT_TRUE(component(report, "unet")->ok());
  EXPECT_TRUE(component(report, "tokenizer")->ok());
  EXPECT_TRUE(component(report, "scheduler")->ok());
}

TEST(ModelCheck, TextToImagePipelineIsIdentifiedButRefused) {
  const fs::path root = make_pipeline("text_to_image");
  json config = read_json(root / "unet/config.json");
  config["in_channels"] = 4;
  write_json(root / "unet/config.json", config);
  const ModelCheckReport report = check_model_folder(root);
  EXPECT_EQ(report.kind, "SD text-to-image");
  EXPECT_FALSE(report.ok());
  const std::string problems = all_problems(report);
  EXPECT_NE(problems.find("not usable for inpainting"), std::string::npos) << problems;
  EXPECT_NE(problems.find("conv_in.weight: shape [32, 9, 3, 3], expected [32, 4, 3, 3]"), std::string::npos) << problems;
}

TEST(ModelCheck, ComponentsThatDisagreeAreReported) {
  const fs::path root = make_pipeline("disagree");
  fs::remove_all(root / "text_encoder");
  copy_folder(oracle_folders() / "clip/text_sd2", root / "text_encoder");  // 48 wide, the UNet expects 32
  const ModelCheckReport report = check_model_folder(root);
  EXPECT_TRUE(component(report, "text_encoder")->ok());
  EXPECT_FALSE(report.ok());
  EXPECT_NE(all_problems(report).find("unet cross_attention_dim 32 differs from the text_encoder hidden_size 48"),
            std::string::npos)
      << all_problems(report);
}

TEST(ModelCheck, UnetKindsByConfig) {
  UNet2DConditionConfig config;
  config.in_channels = 9;
  config.cross_attention_dim = {768, 768, 768, 768};
  EXPECT_EQ(unet_kind(config), "SD1.5-inpainting");
  config.cross_attention_dim = {1024, 1024, 1024, 1024};
  EXPECT_EQ(unet_kind(config), "SD inpainting (other)");  // SD2 uses linear projections
  config.use_linear_projection = true;
  EXPECT_EQ(unet_kind(config), "SD2-inpainting");
  config.in_channels = 4;
  EXPECT_EQ(unet_kind(config), "SD text-to-image");
  EXPECT_FALSE(is_inpainting_unet(config));
}

TEST(ModelCheck, FoldersWithoutAModelAreReported) {
  const fs::path empty = test::scratch_dir("nn_model_check_empty");
  const ModelCheckReport report = check_model_folder(empty);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.layout, "unknown");
  EXPECT_NE(all_problems(report).find("neither model_index.json"), std::string::npos);
  write_json(empty / "config.json", {{"architectures", {"BertModel"}}});
  EXPECT_NE(all_problems(check_model_folder(empty)).find("describes no model genzi knows"), std::string::npos);
  test::expect_error([&] { run_models({"check", (empty / "absent").string()}); }, {"absent"});
}

}  // namespace
}  // namespace genzi::nn
