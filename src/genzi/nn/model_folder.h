#pragma once
// Finding a model's files as users download them: a diffusers pipeline folder (model_index.json with one
// sub-folder per component) or a single transformers / diffusers model folder (config.json + weights).
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/nn/json_config.h"

namespace genzi::nn {

// One model's folder: its config and the safetensors files that hold its weights.
struct ModelFiles {
  std::filesystem::path dir;
  JsonConfig config;
  std::vector<std::filesystem::path> weights;  // one file, or the shards a *.safetensors.index.json names
};

// `stem` is the weight file name without extension: "diffusion_pytorch_model" (diffusers) or "model"
// (transformers). `variant` picks e.g. "<stem>.fp16.safetensors"; empty means the main file, falling back
// to the fp16 variant when that is all the folder has. PyTorch pickles (.bin) are refused with advice.
ModelFiles find_model_files(const std::filesystem::path& dir, const std::string& stem, const std::string& variant = "",
                            const std::string& config_name = "config.json");

// A diffusers pipeline folder: model_index.json names the pipeline class and its components.
struct PipelineFolder {
  std::filesystem::path root;
  JsonConfig index;
  std::string pipeline_class;  // "_class_name", e.g. StableDiffusionInpaintPipeline

  // root/<name>, which model_index.json must list; throws naming model_index.json when it doesn't.
  std::filesystem::path component(const std::string& name) const;
};

PipelineFolder open_pipeline_folder(const std::filesystem::path& root);

}  // namespace genzi::nn
