// Test entry point: the same runtime settings as the genzi binary (huge pages, all cores).
#include <gtest/gtest.h>

#include "genzi/core/runtime.h"

int main(int argc, char** argv) {
  genzi::runtime::init(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
