#pragma once
// safetensors read (mmap) and write. The header parser is torch-free so it can be fuzzed; tensor
// conversion lives in tensor_io.h.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "genzi/core/npy.h"

namespace genzi {

class MappedFile;

struct SafetensorsEntry {
  std::string name;
  DType dtype = DType::f32;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0;  // byte offsets relative to the data buffer
  std::uint64_t end = 0;
};

struct SafetensorsHeader {
  std::map<std::string, std::string> metadata;  // "__metadata__"
  std::vector<SafetensorsEntry> entries;          // sorted by begin offset
  std::uint64_t data_offset = 0;                  // file offset of the data buffer (8 + header length)
};

// Validates the whole layout: length, JSON, dtypes, shapes vs. byte ranges, no overlaps or holes,
// coverage of the data buffer, unique names. Throws genzi::Error naming `origin` and the offending entry
// (field "<tensor>.dtype", "<tensor>.shape", "<tensor>.data_offsets", "header length", "header", ...).
// Known dtypes genzi has no type for (C64, F8_*, F4, F6_*) are rejected as unsupported.
SafetensorsHeader parse_safetensors_header(std::span<const std::uint8_t> file_bytes, const std::string& origin);

// A memory-mapped safetensors file. Tensor bytes are views into the mapping (possibly unaligned: copy them
// out with memcpy rather than reinterpreting them in place).
class SafetensorsFile {
 public:
  explicit SafetensorsFile(const std::filesystem::path& path);
  ~SafetensorsFile();
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const SafetensorsHeader& header() const { return header_; }
  const SafetensorsEntry* find(const std::string& name) const;  // nullptr when absent
  std::span<const std::uint8_t> bytes(const SafetensorsEntry& entry) const;

 private:
  std::filesystem::path path_;
  std::unique_ptr<MappedFile> mapping_;
  SafetensorsHeader header_;
  std::map<std::string, std::size_t> index_;  // name -> position in header_.entries
};

// Writes tensors (raw little-endian C-order bytes, as NdArray holds them) atomically, header padded to 8,
// tensors laid out by descending dtype size then name (as the reference writer does).
void write_safetensors(const std::filesystem::path& path, const std::map<std::string, NdArray>& tensors,
                       const std::map<std::string, std::string>& metadata = {});

}  // namespace genzi
