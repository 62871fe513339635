#include "genzi/core/atomic_file.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "genzi/core/error.h"

namespace genzi {
namespace fs = std::filesystem;

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  // The temp name keeps the extension, because some writers (OpenCV) choose the format by it.
  const fs::path temp = path.parent_path() /
                        (".tmp-" + std::to_string(getpid()) + "-" + path.stem().string() + path.extension().string());
  try {
    write(temp);
    fs::rename(temp, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view bytes) {
  write_atomically(path, [&](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw Error("could not write file", {.file = path.string()});
  });
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open file", {.file = path.string(), .expected = "an existing, readable file"});
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return std::move(buffer).str();
}

}  // namespace genzi
