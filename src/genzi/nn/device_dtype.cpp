#include "genzi/nn/device_dtype.h"

#include <torch/cuda.h>

#include "genzi/core/error.h"

namespace genzi::nn {

at::Device parse_device(const std::string& device, const std::string& field) {
  const bool known = device == "cpu" || device.rfind("cuda", 0) == 0;
  require(known, "unknown device", {.field = field, .value = device, .expected = "cpu, cuda or cuda:N"});
  if (device == "cpu") return at::kCPU;
  require(torch::cuda::is_available(), "CUDA is not available to this libtorch build or on this machine",
          {.field = field, .value = device, .expected = "cpu here"});
  at::Device parsed = at::kCPU;
  try {
    parsed = at::Device(device);
  } catch (const c10::Error&) {
    throw Error("malformed CUDA device", {.field = field, .value = device, .expected = "cuda or cuda:N"});
  }
  const auto count = std::int64_t(torch::cuda::device_count());
  require(!parsed.has_index() || parsed.index() < count, "no such CUDA device",
          {.field = field, .value = device, .expected = "cuda:0 .. cuda:" + std::to_string(count - 1)});
  return parsed;
}

at::ScalarType parse_dtype(const std::string& dtype, const at::Device& device, const std::string& field) {
  if (dtype == "fp32") return at::kFloat;
  if (dtype == "bf16") return at::kBFloat16;
  require(dtype == "fp16", "unknown dtype", {.field = field, .value = dtype, .expected = "fp32, bf16 or fp16"});
  require(device.is_cuda(), "fp16 runs on CUDA only (libtorch 1.13 has no half-precision CPU convolutions)",
          {.field = field, .value = "fp16", .expected = "fp32 or bf16 on the CPU"});
  return at::kHalf;
}

}  // namespace genzi::nn
