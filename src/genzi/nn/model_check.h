#pragma once
// `genzi models check DIR`: what a downloaded model folder is and whether genzi can load it, without loading
// it. Every network is built on the meta device (Weights' check-only mode), so each tensor name and shape is
// checked against the config while no tensor byte is read; dtypes come from the safetensors headers.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "genzi/nn/unet_2d_condition.h"

namespace genzi::nn {

struct ComponentCheck {
  std::string name;   // "unet", "text_encoder", "vae", "tokenizer", "scheduler", "clip", "vitpose"
  std::string model;  // what genzi builds it as: "UNet2DConditionModel", "CLIPTextModel", ...
  std::filesystem::path dir;
  std::vector<std::string> problems;  // config errors, the Weights error text, refused dtypes
  std::vector<std::string> notes;     // facts worth showing (e.g. the shape summary)
  std::int64_t parameters = 0;        // elements of the floating-point tensors stored
  std::map<std::string, std::int64_t> dtypes;  // "F16" -> tensors stored with that dtype
  std::vector<std::filesystem::path> weight_files;

  bool ok() const { return problems.empty(); }
};

struct ModelCheckReport {
  std::filesystem::path dir;
  std::string layout;  // "pipeline" (model_index.json), "model" (config.json) or "unknown"
  std::string kind;    // "SD1.5-inpainting", "CLIP ViT-B/32", "UNet2DConditionModel (SD2-inpainting)", "ViTPose+-B", ...
  std::vector<ComponentCheck> components;
  std::vector<std::string> ignored;   // pipeline components genzi does not use (safety_checker, ...)
  std::vector<std::string> problems;  // folder-level: layout, missing components, components that disagree

  bool ok() const;
};

// Never throws for a bad folder: every problem found is in the report, and one component's errors do not stop
// the checks of the others.
ModelCheckReport check_model_folder(const std::filesystem::path& dir);

// What a UNet config makes its pipeline: "SD1.5-inpainting" (in_channels 9, cross_attention_dim 768, conv
// projections), "SD2-inpainting" (9, 1024, linear projections), "SD inpainting (other)" for any other 9-channel
// UNet, "SD text-to-image" for 4 input channels, else "UNet (in_channels N)".
std::string unet_kind(const UNet2DConditionConfig& config);
bool is_inpainting_unet(const UNet2DConditionConfig& config);

// Plain text lines for the terminal, ending with "OK" or "FAILED: N problems".
std::string format_report(const ModelCheckReport& report);
nlohmann::json report_json(const ModelCheckReport& report);

}  // namespace genzi::nn
