#include "genzi/nn/model_folder.h"

#include <gtest/gtest.h>

#include "genzi/core/atomic_file.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

void touch(const fs::path& path, const std::string& text = "x") {
  fs::create_directories(path.parent_path());
  write_file_atomically(path, text);
}

TEST(ModelFolder, FindsTheMainWeightsThenTheFp16Variant) {
  const fs::path dir = test::scratch_dir("nn_model_folder_variant") / "unet";
  touch(dir / "config.json", "{}");
  touch(dir / "diffusion_pytorch_model.fp16.safetensors");
  EXPECT_EQ(find_model_files(dir, "diffusion_pytorch_model").weights,
            std::vector<fs::path>{dir / "diffusion_pytorch_model.fp16.safetensors"});
  touch(dir / "diffusion_pytorch_model.safetensors");
  EXPECT_EQ(find_model_files(dir, "diffusion_pytorch_model").weights,
            std::vector<fs::path>{dir / "diffusion_pytorch_model.safetensors"});
  EXPECT_EQ(find_model_files(dir, "diffusion_pytorch_model", "fp16").weights,
            std::vector<fs::path>{dir / "diffusion_pytorch_model.fp16.safetensors"});
}

TEST(ModelFolder, ReadsShardIndexes) {
  const fs::path dir = test::scratch_dir("nn_model_folder_shards");
  touch(dir / "config.json", "{}");
  touch(dir / "model-00001-of-00002.safetensors");
  touch(dir / "model-00002-of-00002.safetensors");
  touch(dir / "model.safetensors.index.json",
        R"({"weight_map": {"a": "model-00001-of-00002.safetensors", "b": "model-00002-of-00002.safetensors",
                           "c": "model-00001-of-00002.safetensors"}})");
  EXPECT_EQ(find_model_files(dir, "model").weights,
            (std::vector<fs::path>{dir / "model-00001-of-00002.safetensors", dir / "model-00002-of-00002.safetensors"}));
  touch(dir / "model.safetensors.index.json", R"({"weight_map": {"a": "model-00003-of-00002.safetensors"}})");
  test::expect_error([&] { find_model_files(dir, "model"); }, {"model-00003-of-00002.safetensors", "not found"});
}

TEST(ModelFolder, RefusesPickleWeightsWithAdvice) {
  const fs::path dir = test::scratch_dir("nn_model_folder_pickle");
  touch(dir / "config.json", "{}");
  touch(dir / "pytorch_model.bin");
  touch(dir / "model.bin");
  test::expect_error([&] { find_model_files(dir, "model"); }, {"pickle", "safetensors", dir.string()});
  test::expect_error([&] { find_model_files(dir / "absent", "model"); }, {"absent", "not found"});
}

TEST(ModelFolder, PipelineComponentsComeFromTheIndex) {
  const fs::path root = test::scratch_dir("nn_model_folder_pipeline");
  touch(root / "model_index.json",
        R"({"_class_name": "StableDiffusionInpaintPipeline", "unet": ["diffusers", "UNet2DConditionModel"],
            "vae": ["diffusers", "AutoencoderKL"]})");
  fs::create_directories(root / "unet");
  const PipelineFolder folder = open_pipeline_folder(root);
  EXPECT_EQ(folder.pipeline_class, "StableDiffusionInpaintPipeline");
  EXPECT_EQ(folder.component("unet"), root / "unet");
  test::expect_error([&] { folder.component("text_encoder"); }, {"model_index.json", "text_encoder"});
  test::expect_error([&] { folder.component("vae"); }, {"vae", "component folder not found"});
}

}  // namespace
}  // namespace genzi::nn
