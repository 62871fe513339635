#pragma once
// NdArray / safetensors <-> libtorch tensors. A torch-side header: include it only from TORCH_SOURCES.
//
// torch 1.13 has no uint16/32/64 tensors, so unsigned data is widened: u16 -> int32, u32 -> int64,
// u64 -> int64 (a u64 value above int64 max is an error). Everything else maps one to one
// (bool <-> kBool, f16 <-> kHalf, bf16 <-> kBFloat16).
#include <ATen/ATen.h>

#include <filesystem>
#include <map>
#include <string>

#include "genzi/core/npy.h"
#include "genzi/core/safetensors.h"

namespace genzi {

// A new CPU tensor holding a copy of the array.
at::Tensor to_tensor(const NdArray& array);

// A tensor's shape for error messages, as "(2, 21, 3)".
std::string shape_text(const at::Tensor& tensor);
// The same with the dtype and device, as "(2, 21, 3) Float on cpu".
std::string tensor_text(const at::Tensor& tensor);
// A copy of any tensor (any device, contiguous or not) as C-order bytes. Throws for dtypes genzi has
// no DType for (complex, quantized, ...).
NdArray from_tensor(const at::Tensor& tensor);

// A CPU tensor copied out of the mapping; throws genzi::Error naming the file when `name` is absent.
at::Tensor load_tensor(const SafetensorsFile& file, const std::string& name);
std::map<std::string, at::Tensor> load_safetensors(const std::filesystem::path& path);
void save_safetensors(const std::filesystem::path& path, const std::map<std::string, at::Tensor>& tensors,
                      const std::map<std::string, std::string>& metadata = {});

}  // namespace genzi
