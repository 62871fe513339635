#include "genzi/core/tensor_io.h"

#include <cstring>
#include <limits>

#include "genzi/core/error.h"

namespace genzi {
namespace {

at::ScalarType scalar_type(DType dtype) {
  switch (dtype) {
    case DType::f32: return at::kFloat;
    case DType::f64: return at::kDouble;
    case DType::f16: return at::kHalf;
    case DType::bf16: return at::kBFloat16;
    case DType::i8: return at::kChar;
    case DType::i16: return at::kShort;
    case DType::i32: return at::kInt;
    case DType::i64: return at::kLong;
    case DType::u8: return at::kByte;
    case DType::boolean: return at::kBool;
    case DType::u16: return at::kInt;   // widened, see tensor_io.h
    case DType::u32: return at::kLong;
    case DType::u64: return at::kLong;
  }
  throw Error("invalid dtype value", {.field = "dtype"});
}

DType genzi_dtype(at::ScalarType type) {
  switch (type) {
    case at::kFloat: return DType::f32;
    case at::kDouble: return DType::f64;
    case at::kHalf: return DType::f16;
    case at::kBFloat16: return DType::bf16;
    case at::kChar: return DType::i8;
    case at::kShort: return DType::i16;
    case at::kInt: return DType::i32;
    case at::kLong: return DType::i64;
    case at::kByte: return DType::u8;
    case at::kBool: return DType::boolean;
    default:
      throw Error("tensor dtype has no genzi equivalent", {.field = "dtype", .value = c10::toString(type),
                                                           .expected = "float, double, half, bfloat16, int8..int64, uint8 or bool"});
  }
}

template <class From, class To>
void widen(const std::uint8_t* in, To* out, std::size_t count, const std::string& origin) {
  for (std::size_t i = 0; i < count; ++i) {
    From v;
    std::memcpy(&v, in + i * sizeof(From), sizeof(From));
    if constexpr (sizeof(From) == sizeof(To)) {
      if (v > static_cast<From>(std::numeric_limits<To>::max())) {
        throw Error("u64 value does not fit int64", {.file = origin, .field = "element " + std::to_string(i), .value = std::to_string(v)});
      }
    }
    out[i] = static_cast<To>(v);
  }
}

// `bytes` may be unaligned (safetensors mappings), so it is only ever memcpy'd.
at::Tensor tensor_from_bytes(DType dtype, const std::vector<std::int64_t>& shape, std::span<const std::uint8_t> bytes,
                             const std::string& origin) {
  const auto size = checked_byte_size(dtype, shape);
  if (!size || *size != bytes.size()) {
    throw Error("array bytes do not match its shape", {.file = origin, .field = "shape",
                                                       .value = std::to_string(bytes.size()) + " bytes"});
  }
  at::Tensor t = at::empty(shape, at::TensorOptions().dtype(scalar_type(dtype)));
  const std::size_t count = static_cast<std::size_t>(t.numel());
  if (count == 0) return t;
  switch (dtype) {
    case DType::u16: widen<std::uint16_t>(bytes.data(), t.data_ptr<std::int32_t>(), count, origin); break;
    case DType::u32: widen<std::uint32_t>(bytes.data(), t.data_ptr<std::int64_t>(), count, origin); break;
    case DType::u64: widen<std::uint64_t>(bytes.data(), t.data_ptr<std::int64_t>(), count, origin); break;
    default: std::memcpy(t.data_ptr(), bytes.data(), bytes.size()); break;
  }
  return t;
}

}  // namespace

at::Tensor to_tensor(const NdArray& array) { return tensor_from_bytes(array.dtype, array.shape, array.bytes, ""); }

NdArray from_tensor(const at::Tensor& tensor) {
  if (!tensor.defined()) throw Error("tensor is undefined", {.field = "tensor"});
  NdArray array;
  array.dtype = genzi_dtype(tensor.scalar_type());
  const at::Tensor dense = tensor.detach().to(at::kCPU).contiguous();
  array.shape.assign(dense.sizes().begin(), dense.sizes().end());
  array.bytes.resize(dense.numel() * dense.element_size());
  if (!array.bytes.empty()) std::memcpy(array.bytes.data(), dense.data_ptr(), array.bytes.size());
  return array;
}

at::Tensor load_tensor(const SafetensorsFile& file, const std::string& name) {
  const SafetensorsEntry* entry = file.find(name);
  if (entry == nullptr) throw Error("no tensor with this name", {.file = file.path().string(), .field = name});
  return tensor_from_bytes(entry->dtype, entry->shape, file.bytes(*entry), file.path().string());
}

std::map<std::string, at::Tensor> load_safetensors(const std::filesystem::path& path) {
  const SafetensorsFile file(path);
  std::map<std::string, at::Tensor> tensors;
  for (const SafetensorsEntry& entry : file.header().entries) tensors.emplace(entry.name, load_tensor(file, entry.name));
  return tensors;
}

void save_safetensors(const std::filesystem::path& path, const std::map<std::string, at::Tensor>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  std::map<std::string, NdArray> arrays;
  for (const auto& [name, tensor] : tensors) {
    try {
      arrays.emplace(name, from_tensor(tensor));
    } catch (const Error& e) {
      ErrorContext context = e.context();
      context.file = path.string();
      context.field = name + (context.field.empty() ? "" : "." + context.field);
      throw Error(e.message(), context);
    }
  }
  write_safetensors(path, arrays, metadata);
}

std::string shape_text(const at::Tensor& tensor) {
  std::string out = "(";
  for (int64_t i = 0; i < tensor.dim(); ++i) out += (i ? ", " : "") + std::to_string(tensor.size(i));
  return out + ")";
}

std::string tensor_text(const at::Tensor& tensor) {
  return shape_text(tensor) + " " + c10::toString(tensor.scalar_type()) + " on " + tensor.device().str();
}

}  // namespace genzi
