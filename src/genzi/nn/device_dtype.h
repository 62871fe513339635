#pragma once
// The dtype and device names users give (--dtype fp32|bf16|fp16, --device cpu|cuda[:N]) as libtorch values.
#include <ATen/ATen.h>

#include <string>

namespace genzi::nn {

// Throws genzi::Error naming `field`: an unknown device, CUDA in a build or on a machine without it.
at::Device parse_device(const std::string& device, const std::string& field = "--device");
// Throws genzi::Error naming `field`: an unknown dtype, or fp16 on the CPU (libtorch 1.13 has no half-precision
// CPU convolutions).
at::ScalarType parse_dtype(const std::string& dtype, const at::Device& device, const std::string& field = "--dtype");

}  // namespace genzi::nn
