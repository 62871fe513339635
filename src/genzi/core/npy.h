#pragma once
// NumPy .npy and .npz, read and write, without torch (so the parsers can be fuzzed alone).
// Supported dtypes: f4 f8 i1 i2 i4 i8 u1 u2 u4 u8 b1, little-endian or '|'; C and Fortran order.
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace genzi {

enum class DType { f32, f64, i8, i16, i32, i64, u8, u16, u32, u64, boolean, f16, bf16 };

std::size_t dtype_size(DType dtype);
const char* dtype_name(DType dtype);  // "f32", "i64", ...

// An n-d array as stored: raw little-endian bytes in C order (Fortran input is transposed on read).
struct NdArray {
  DType dtype = DType::f32;
  std::vector<std::int64_t> shape;
  std::vector<std::uint8_t> bytes;

  std::int64_t numel() const;
  // Element i (C order) converted to double / int64, whatever the stored dtype.
  double as_double(std::int64_t i) const;
  std::int64_t as_int(std::int64_t i) const;
  std::vector<double> to_doubles() const;
  std::vector<float> to_floats() const;
  std::vector<std::int64_t> to_ints() const;

  static NdArray from_floats(std::vector<std::int64_t> shape, std::span<const float> values);
  static NdArray from_doubles(std::vector<std::int64_t> shape, std::span<const double> values);
  static NdArray from_ints(std::vector<std::int64_t> shape, std::span<const std::int64_t> values, DType dtype = DType::i64);
};

// Parses a whole .npy file image; `origin` names it in errors. Throws genzi::Error on anything malformed.
NdArray parse_npy(std::span<const std::uint8_t> file_bytes, const std::string& origin);
std::vector<std::uint8_t> serialize_npy(const NdArray& array);  // version 1.0, C order

NdArray read_npy(const std::filesystem::path& path);
void write_npy(const std::filesystem::path& path, const NdArray& array);  // atomic

// .npz: a zip of .npy members, stored or deflated. Members with object dtype ('|O', pickled) are skipped
// with a warning that names them; `skipped` (if given) receives their names.
using NpzArchive = std::map<std::string, NdArray>;  // key = member name without ".npy"
NpzArchive parse_npz(std::span<const std::uint8_t> file_bytes, const std::string& origin,
                     std::vector<std::string>* skipped = nullptr);
NpzArchive read_npz(const std::filesystem::path& path, std::vector<std::string>* skipped = nullptr);
void write_npz(const std::filesystem::path& path, const NpzArchive& archive, bool compress = true);  // atomic

}  // namespace genzi
