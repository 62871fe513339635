// DType and NdArray: element access and conversion, shared by the npy, npz and safetensors code.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "genzi/core/error.h"
#include "genzi/core/npy.h"

namespace genzi {
namespace {

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1fu;
  const std::uint32_t mantissa = h & 0x3ffu;
  if (exponent == 0) {  // zero or subnormal: mantissa * 2^-24
    const float magnitude = std::ldexp(static_cast<float>(mantissa), -24);
    return sign ? -magnitude : magnitude;
  }
  if (exponent == 31) return std::bit_cast<float>(sign | 0x7f800000u | (mantissa << 13));  // inf / NaN
  return std::bit_cast<float>(sign | ((exponent + 112) << 23) | (mantissa << 13));
}

// Round to nearest even, like torch and numpy.
std::uint16_t float_to_half(float value) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  const std::uint16_t sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  bits &= 0x7fffffffu;
  if (bits >= 0x7f800000u) return sign | (bits > 0x7f800000u ? 0x7e00u : 0x7c00u);  // NaN / inf
  if (bits >= 0x47800000u) return sign | 0x7c00u;                                    // >= 2^16: inf
  if (bits < 0x38800000u) {
    // Below 2^-14 the half is subnormal: adding 0.5f lines the half's 2^-24 unit up with the float's
    // last mantissa bit, so the FPU does the rounding.
    const float shifted = std::bit_cast<float>(bits) + 0.5f;
    return sign | static_cast<std::uint16_t>(std::bit_cast<std::uint32_t>(shifted) - 0x3f000000u);
  }
  const std::uint32_t odd = (bits >> 13) & 1u;
  bits += 0xc8000fffu + odd;  // rebias the exponent by -112 (mod 2^32) and add the rounding bias
  return sign | static_cast<std::uint16_t>(bits >> 13);
}

float bf16_to_float(std::uint16_t b) { return std::bit_cast<float>(std::uint32_t(b) << 16); }

std::uint16_t float_to_bf16(float value) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  if ((bits & 0x7fffffffu) > 0x7f800000u) return static_cast<std::uint16_t>((bits >> 16) | 0x40u);  // quiet NaN
  return static_cast<std::uint16_t>((bits + 0x7fffu + ((bits >> 16) & 1u)) >> 16);
}

template <class T>
T load(const std::uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

template <class T>
void store(std::uint8_t* p, T value) {
  std::memcpy(p, &value, sizeof(T));
}

const std::uint8_t* element(const NdArray& a, std::int64_t i) {
  const std::int64_t n = a.numel();
  if (i < 0 || i >= n) {
    throw Error("element index out of range", {.field = "index", .value = std::to_string(i),
                                               .expected = "0 <= index < " + std::to_string(n)});
  }
  const std::size_t size = dtype_size(a.dtype);
  if (a.bytes.size() != static_cast<std::size_t>(n) * size) {
    throw Error("array bytes do not match its shape", {.field = "bytes", .value = std::to_string(a.bytes.size()),
                                                       .expected = std::to_string(std::uint64_t(n) * size)});
  }
  return a.bytes.data() + static_cast<std::size_t>(i) * size;
}

NdArray make_array(DType dtype, std::vector<std::int64_t> shape, std::size_t value_count) {
  const auto size = checked_byte_size(dtype, shape);
  if (!size || *size != value_count * dtype_size(dtype)) {
    throw Error("value count does not match the shape", {.field = "shape", .value = std::to_string(value_count) + " values"});
  }
  NdArray a;
  a.dtype = dtype;
  a.shape = std::move(shape);
  a.bytes.resize(*size);
  return a;
}

}  // namespace

std::size_t dtype_size(DType dtype) {
  switch (dtype) {
    case DType::f64: case DType::i64: case DType::u64: return 8;
    case DType::f32: case DType::i32: case DType::u32: return 4;
    case DType::i16: case DType::u16: case DType::f16: case DType::bf16: return 2;
    case DType::i8: case DType::u8: case DType::boolean: return 1;
  }
  throw Error("invalid dtype value", {.field = "dtype", .value = std::to_string(static_cast<int>(dtype))});
}

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::f32: return "f32";
    case DType::f64: return "f64";
    case DType::i8: return "i8";
    case DType::i16: return "i16";
    case DType::i32: return "i32";
    case DType::i64: return "i64";
    case DType::u8: return "u8";
    case DType::u16: return "u16";
    case DType::u32: return "u32";
    case DType::u64: return "u64";
    case DType::boolean: return "bool";
    case DType::f16: return "f16";
    case DType::bf16: return "bf16";
  }
  return "invalid";
}

std::optional<std::uint64_t> checked_byte_size(DType dtype, std::span<const std::int64_t> shape) {
  std::int64_t product = static_cast<std::int64_t>(dtype_size(dtype));
  bool has_zero = false;
  for (const std::int64_t d : shape) {
    if (d < 0) return std::nullopt;
    if (d == 0) {
      has_zero = true;
      continue;
    }
    if (__builtin_mul_overflow(product, d, &product)) return std::nullopt;
  }
  return has_zero ? 0 : static_cast<std::uint64_t>(product);
}

std::int64_t NdArray::numel() const {
  const auto size = checked_byte_size(dtype, shape);
  if (!size) throw Error("array shape is negative or too large", {.field = "shape"});
  return static_cast<std::int64_t>(*size / dtype_size(dtype));
}

double NdArray::as_double(std::int64_t i) const {
  const std::uint8_t* p = element(*this, i);
  switch (dtype) {
    case DType::f32: return load<float>(p);
    case DType::f64: return load<double>(p);
    case DType::i8: return load<std::int8_t>(p);
    case DType::i16: return load<std::int16_t>(p);
    case DType::i32: return load<std::int32_t>(p);
    case DType::i64: return static_cast<double>(load<std::int64_t>(p));
    case DType::u8: return load<std::uint8_t>(p);
    case DType::u16: return load<std::uint16_t>(p);
    case DType::u32: return load<std::uint32_t>(p);
    case DType::u64: return static_cast<double>(load<std::uint64_t>(p));
    case DType::boolean: return load<std::uint8_t>(p) != 0 ? 1.0 : 0.0;
    case DType::f16: return half_to_float(load<std::uint16_t>(p));
    case DType::bf16: return bf16_to_float(load<std::uint16_t>(p));
  }
  return 0.0;
}

std::int64_t NdArray::as_int(std::int64_t i) const {
  const std::uint8_t* p = element(*this, i);
  switch (dtype) {
    case DType::i8: return load<std::int8_t>(p);
    case DType::i16: return load<std::int16_t>(p);
    case DType::i32: return load<std::int32_t>(p);
    case DType::i64: return load<std::int64_t>(p);
    case DType::u8: return load<std::uint8_t>(p);
    case DType::u16: return load<std::uint16_t>(p);
    case DType::u32: return load<std::uint32_t>(p);
    case DType::boolean: return load<std::uint8_t>(p) != 0 ? 1 : 0;
    case DType::u64: {
      const std::uint64_t v = load<std::uint64_t>(p);
      if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        throw Error("u64 value does not fit int64", {.field = "element " + std::to_string(i), .value = std::to_string(v)});
      }
      return static_cast<std::int64_t>(v);
    }
    case DType::f32: case DType::f64: case DType::f16: case DType::bf16: {
      const double v = std::trunc(as_double(i));
      // 2^63 is exactly representable; anything >= it (or NaN) has no int64 value.
      if (!(v >= -9223372036854775808.0 && v < 9223372036854775808.0)) {
        throw Error("float value has no int64 equivalent", {.field = "element " + std::to_string(i), .value = std::to_string(v)});
      }
      return static_cast<std::int64_t>(v);
    }
  }
  return 0;
}

std::vector<double> NdArray::to_doubles() const {
  std::vector<double> out(static_cast<std::size_t>(numel()));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = as_double(static_cast<std::int64_t>(i));
  return out;
}

std::vector<float> NdArray::to_floats() const {
  std::vector<float> out(static_cast<std::size_t>(numel()));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(as_double(static_cast<std::int64_t>(i)));
  return out;
}

std::vector<std::int64_t> NdArray::to_ints() const {
  std::vector<std::int64_t> out(static_cast<std::size_t>(numel()));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = as_int(static_cast<std::int64_t>(i));
  return out;
}

NdArray NdArray::from_floats(std::vector<std::int64_t> shape, std::span<const float> values) {
  NdArray a = make_array(DType::f32, std::move(shape), values.size());
  if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
  return a;
}

NdArray NdArray::from_doubles(std::vector<std::int64_t> shape, std::span<const double> values) {
  NdArray a = make_array(DType::f64, std::move(shape), values.size());
  if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
  return a;
}

NdArray NdArray::from_ints(std::vector<std::int64_t> shape, std::span<const std::int64_t> values, DType dtype) {
  NdArray a = make_array(dtype, std::move(shape), values.size());
  const std::size_t size = dtype_size(dtype);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::int64_t v = values[i];
    std::uint8_t* p = a.bytes.data() + i * size;
    const auto fits = [&](std::int64_t lo, std::int64_t hi) {
      if (v < lo || v > hi) {
        throw Error("integer value does not fit the dtype", {.field = std::string(dtype_name(dtype)) + " element " + std::to_string(i),
                                                             .value = std::to_string(v),
                                                             .expected = std::to_string(lo) + ".." + std::to_string(hi)});
      }
    };
    switch (dtype) {
      case DType::i8: fits(INT8_MIN, INT8_MAX); store(p, static_cast<std::int8_t>(v)); break;
      case DType::i16: fits(INT16_MIN, INT16_MAX); store(p, static_cast<std::int16_t>(v)); break;
      case DType::i32: fits(INT32_MIN, INT32_MAX); store(p, static_cast<std::int32_t>(v)); break;
      case DType::i64: store(p, v); break;
      case DType::u8: fits(0, UINT8_MAX); store(p, static_cast<std::uint8_t>(v)); break;
      case DType::u16: fits(0, UINT16_MAX); store(p, static_cast<std::uint16_t>(v)); break;
      case DType::u32: fits(0, UINT32_MAX); store(p, static_cast<std::uint32_t>(v)); break;
      case DType::u64: fits(0, INT64_MAX); store(p, static_cast<std::uint64_t>(v)); break;
      case DType::boolean: fits(0, 1); store(p, static_cast<std::uint8_t>(v)); break;
      case DType::f32: store(p, static_cast<float>(v)); break;
      case DType::f64: store(p, static_cast<double>(v)); break;
      case DType::f16: store(p, float_to_half(static_cast<float>(v))); break;
      case DType::bf16: store(p, float_to_bf16(static_cast<float>(v))); break;
    }
  }
  return a;
}

}  // namespace genzi
