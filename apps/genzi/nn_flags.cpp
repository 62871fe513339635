#include "nn_flags.h"

#include <torch/cuda.h>

#include <CLI/CLI.hpp>

#include "genzi/core/error.h"
#include "genzi/nn/model_check.h"

namespace genzi::cli {

void add_model_flags(CLI::App& command, ModelFlags& flags) {
  command.add_option("--dtype", flags.dtype, "fp32 | bf16 (CPU) | fp16 (CUDA)")
      ->check(CLI::IsMember({"fp32", "bf16", "fp16"}));
  command.add_option("--device", flags.device, "cpu | cuda | cuda:N");
  command.add_option("--variant", flags.variant, "weight file variant to load, e.g. fp16 (diffusion_pytorch_model.fp16.safetensors)");
}

at::Device model_device(const ModelFlags& flags) {
  const bool known = flags.device == "cpu" || flags.device.rfind("cuda", 0) == 0;
  require(known, "unknown device", {.field = "--device", .value = flags.device, .expected = "cpu, cuda or cuda:N"});
  if (flags.device == "cpu") return at::kCPU;
  require(torch::cuda::is_available(), "CUDA is not available to this libtorch build or on this machine",
          {.field = "--device", .value = flags.device, .expected = "cpu here"});
  try {
    return at::Device(flags.device);
  } catch (const c10::Error&) {
    throw Error("malformed CUDA device", {.field = "--device", .value = flags.device, .expected = "cuda or cuda:N"});
  }
}

at::ScalarType model_dtype(const ModelFlags& flags) {
  if (flags.dtype == "fp32") return at::kFloat;
  if (flags.dtype == "bf16") return at::kBFloat16;
  require(flags.dtype == "fp16", "unknown dtype", {.field = "--dtype", .value = flags.dtype, .expected = "fp32, bf16 or fp16"});
  require(model_device(flags).is_cuda(), "fp16 runs on CUDA only (libtorch 1.13 has no half-precision CPU convolutions)",
          {.field = "--dtype", .value = "fp16", .expected = "fp32 or bf16 on the CPU"});
  return at::kHalf;
}

nn::InpaintOptions inpaint_options(const ModelFlags& flags) {
  nn::InpaintOptions options;
  options.dtype = model_dtype(flags);
  options.device = model_device(flags);
  options.variant = flags.variant;
  return options;
}

nlohmann::json model_record(const std::string& dir, const ModelFlags& flags) {
  return {{"folder", dir}, {"kind", nn::check_model_folder(dir).kind}, {"dtype", flags.dtype},
          {"device", flags.device}, {"variant", flags.variant}};
}

}  // namespace genzi::cli
