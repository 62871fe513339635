#include "test_paths.h"

#include <unistd.h>

#include <string>

namespace genzi::test {

std::filesystem::path source_dir() { return GENZI_SOURCE_DIR; }

std::filesystem::path scenes_dir() { return source_dir() / "data" / "scenes"; }

std::filesystem::path test_data_dir() { return source_dir() / "tests" / "data"; }

std::filesystem::path scratch_root() {
  return std::filesystem::temp_directory_path() / ("genzi-test-" + std::to_string(getuid())) / std::to_string(getpid());
}

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = scratch_root() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace genzi::test
