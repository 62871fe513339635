#include "genzi/core/atomic_file.h"

#include <gtest/gtest.h>

#include "genzi/core/error.h"
#include "test_paths.h"

namespace genzi {
namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReadsBack) {
  const fs::path dir = test::scratch_dir("atomic_write");
  write_file_atomically(dir / "sub" / "a.txt", "hello");
  EXPECT_EQ(read_file(dir / "sub" / "a.txt"), "hello");
}

TEST(AtomicFile, FailedWriteLeavesNothingBehind) {
  const fs::path dir = test::scratch_dir("atomic_fail");
  EXPECT_THROW(write_atomically(dir / "out.bin",
                                [](const fs::path& temp) {
                                  write_file_atomically(temp, "partial");
                                  throw Error("writer failed");
                                }),
               Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AtomicFile, MissingFileNamesThePath) {
  try {
    read_file("/nonexistent/genzi/file.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "/nonexistent/genzi/file.txt");
  }
}

}  // namespace genzi
