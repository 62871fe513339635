// Test entry point: the same runtime settings as the genzi binary (huge pages, all cores).
#include <gtest/gtest.h>

#include <filesystem>
#include <system_error>

#include "genzi/core/runtime.h"
#include "test_paths.h"

int main(int argc, char** argv) {
  genzi::runtime::init(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  // A passing process leaves nothing behind; a failing one keeps its scratch folders for a look.
  if (result == 0) {
    std::error_code ignored;
    std::filesystem::remove_all(genzi::test::scratch_root(), ignored);
  }
  return result;
}
