#pragma once
// The .npy header on its own, for npy.cpp and npz.cpp (npz streams members and must look at the header
// before it decides whether to read, skip or reject the payload). Not for use outside core.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "genzi/core/npy.h"

namespace genzi::npy_format {

// Magic (6) + version (2) + header length (2 for version 1.0, 4 for 2.0 and 3.0).
inline constexpr std::size_t max_preamble_size = 12;

struct Header {
  bool is_object = false;  // descr '|O' (pickled Python objects) or a string dtype: no numbers to read
  DType dtype = DType::f32;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
  std::size_t data_offset = 0;  // where the array data starts, from the start of the file
  std::uint64_t data_size = 0;  // numel * itemsize (0 for object arrays)
};

// The total header size (= data_offset) read from the preamble; `prefix` holds the first
// min(file size, max_preamble_size) bytes. Throws on a bad magic or version.
std::size_t header_size(std::span<const std::uint8_t> prefix, const std::string& origin);

// Parses the header; `bytes` holds at least header_size(...) bytes of the file.
Header parse_header(std::span<const std::uint8_t> bytes, const std::string& origin);

// True when the payload is already in C order (C order, or Fortran with at most one axis longer than 1),
// so it can be used as NdArray::bytes as it is.
bool is_c_order(const Header& header);

// Builds the array from exactly header.data_size payload bytes, transposing Fortran order into C order.
NdArray decode(const Header& header, std::span<const std::uint8_t> payload);

}  // namespace genzi::npy_format
