#include "nn_flags.h"

#include <CLI/CLI.hpp>

#include "genzi/nn/device_dtype.h"
#include "genzi/nn/model_check.h"

namespace genzi::cli {

void add_model_flags(CLI::App& command, ModelFlags& flags) {
  command.add_option("--dtype", flags.dtype, "fp32 | bf16 (CPU) | fp16 (CUDA)")
      ->check(CLI::IsMember({"fp32", "bf16", "fp16"}));
  command.add_option("--device", flags.device, "cpu | cuda | cuda:N");
  command.add_option("--variant", flags.variant, "weight file variant to load, e.g. fp16 (diffusion_pytorch_model.fp16.safetensors)");
}

at::Device model_device(const ModelFlags& flags) { return nn::parse_device(flags.device); }

at::ScalarType model_dtype(const ModelFlags& flags) { return nn::parse_dtype(flags.dtype, model_device(flags)); }

nn::InpaintOptions inpaint_options(const ModelFlags& flags) {
  nn::InpaintOptions options;
  options.dtype = model_dtype(flags);
  options.device = model_device(flags);
  options.variant = flags.variant;
  return options;
}

nlohmann::json model_record(const nn::ModelLocation& model, const ModelFlags& flags) {
  nlohmann::json record = {{"folder", model.path.string()}, {"kind", nn::check_model_folder(model.path).kind},
                           {"dtype", flags.dtype}, {"device", flags.device}, {"variant", flags.variant}};
  nn::record_cache_source(model, record);
  return record;
}

}  // namespace genzi::cli
