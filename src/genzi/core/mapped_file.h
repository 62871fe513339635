#pragma once
// A read-only memory map of a whole file, so large model and grid files are parsed without first
// copying them onto the heap. The file must not be truncated while mapped.
#include <cstdint>
#include <filesystem>
#include <span>

namespace genzi {

class MappedFile {
 public:
  // Throws genzi::Error naming the file when it cannot be opened or mapped.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::uint8_t> bytes() const { return {data_, size_}; }

 private:
  const std::uint8_t* data_ = nullptr;  // null for an empty file (mmap cannot map zero bytes)
  std::size_t size_ = 0;
};

}  // namespace genzi
