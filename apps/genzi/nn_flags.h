#pragma once
// The flags every command that runs a network shares (--dtype, --device, --variant) and how a run records the
// model it used.
#include <ATen/ATen.h>

#include <nlohmann/json.hpp>
#include <string>

#include "genzi/nn/hf_cache.h"
#include "genzi/nn/sd_inpaint_pipeline.h"

namespace CLI {
class App;
}

namespace genzi::cli {

struct ModelFlags {
  std::string dtype = "fp32";  // fp32 | bf16 (CPU) | fp16 (CUDA)
  std::string device = "cpu";  // cpu | cuda[:N]
  std::string variant;         // weight file variant ("fp16"); empty: the main files
};
void add_model_flags(CLI::App& command, ModelFlags& flags);

// nn::parse_device / nn::parse_dtype of the flags (errors name --device / --dtype).
at::ScalarType model_dtype(const ModelFlags& flags);
at::Device model_device(const ModelFlags& flags);
nn::InpaintOptions inpaint_options(const ModelFlags& flags);

// {"folder", "kind" (what genzi models check calls it), "dtype", "device", "variant"} for run records, plus
// "repo_id", "revision" and "commit" when the folder is a Hugging Face cache snapshot (nn::locate_model).
nlohmann::json model_record(const nn::ModelLocation& model, const ModelFlags& flags);

}  // namespace genzi::cli
