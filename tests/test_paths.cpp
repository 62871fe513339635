#include "test_paths.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace genzi::test {

std::filesystem::path source_dir() { return GENZI_SOURCE_DIR; }

std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("GENZI_SHARED_DIR"); env != nullptr && *env != '\0') return env;
  return std::filesystem::weakly_canonical(GENZI_SHARED_DIR);
}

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
