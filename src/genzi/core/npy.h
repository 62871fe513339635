#pragma once
// NumPy .npy and .npz, read and write, without torch (so the parsers can be fuzzed alone).
// Supported dtypes: f2 f4 f8 i1 i2 i4 i8 u1 u2 u4 u8 b1, little-endian ('<', '|', '='); versions 1.0-3.0;
// C and Fortran order. Big-endian, structured, string and object dtypes are rejected with a genzi::Error.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace genzi {

enum class DType { f32, f64, i8, i16, i32, i64, u8, u16, u32, u64, boolean, f16, bf16 };

std::size_t dtype_size(DType dtype);
const char* dtype_name(DType dtype);  // "f32", "i64", ...

// numel(shape) * dtype_size, or nullopt when a dimension is negative or the product (ignoring zero
// dimensions) overflows int64. Parsers call it before trusting a header's shape.
std::optional<std::uint64_t> checked_byte_size(DType dtype, std::span<const std::int64_t> shape);

// An n-d array as stored: raw little-endian bytes in C order (Fortran input is transposed on read).
// The accessors check the index and that `bytes` holds numel * dtype_size bytes.
struct NdArray {
  DType dtype = DType::f32;
  std::vector<std::int64_t> shape;
  std::vector<std::uint8_t> bytes;

  std::int64_t numel() const;
  // Element i (C order) converted to double / int64, whatever the stored dtype. as_int truncates
  // floats toward zero and throws for NaN or values outside int64 (and for u64 values above int64 max).
  double as_double(std::int64_t i) const;
  std::int64_t as_int(std::int64_t i) const;
  std::vector<double> to_doubles() const;
  std::vector<float> to_floats() const;
  std::vector<std::int64_t> to_ints() const;

  static NdArray from_floats(std::vector<std::int64_t> shape, std::span<const float> values);
  static NdArray from_doubles(std::vector<std::int64_t> shape, std::span<const double> values);
  // Stores the values as `dtype`; throws when a value does not fit it (bool takes only 0 and 1).
  static NdArray from_ints(std::vector<std::int64_t> shape, std::span<const std::int64_t> values, DType dtype = DType::i64);
};

// Parses a whole .npy file image; `origin` names it in errors. Throws genzi::Error on anything malformed.
NdArray parse_npy(std::span<const std::uint8_t> file_bytes, const std::string& origin);
std::vector<std::uint8_t> serialize_npy(const NdArray& array);  // version 1.0 (2.0 for huge headers), C order; no bf16

NdArray read_npy(const std::filesystem::path& path);
void write_npy(const std::filesystem::path& path, const NdArray& array);  // atomic

// .npz: a zip of .npy members, stored or deflated. Members that hold no numeric array (object dtype '|O',
// i.e. pickled, or names not ending in ".npy") are skipped with one warning that names them; `skipped`
// (if given) receives their names as stored in the zip. Duplicate keys are an error.
using NpzArchive = std::map<std::string, NdArray>;  // key = member name without ".npy"
NpzArchive parse_npz(std::span<const std::uint8_t> file_bytes, const std::string& origin,
                     std::vector<std::string>* skipped = nullptr);
NpzArchive read_npz(const std::filesystem::path& path, std::vector<std::string>* skipped = nullptr);
void write_npz(const std::filesystem::path& path, const NpzArchive& archive, bool compress = true);  // atomic

// Already serialised .npy members (name without ".npy", bytes), in this order: for members NdArray cannot hold,
// such as strings. write_npz is this over serialize_npy. Member dates are fixed, so the bytes are reproducible.
using NpzMembers = std::vector<std::pair<std::string, std::vector<std::uint8_t>>>;
void write_npz_members(const std::filesystem::path& path, const NpzMembers& members, bool compress = true);  // atomic

// A 0-d numpy unicode array ('<U<n>'), the form np.savez gives a Python str; readable without pickle.
// Throws genzi::Error (naming `field`) for non-ASCII text.
std::vector<std::uint8_t> serialize_npy_string(const std::string& text, const std::string& field);

}  // namespace genzi
