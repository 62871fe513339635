#pragma once
// Runs tests/oracle/vposer_oracle.py in the oracle venv (scripts/setup-oracles.sh). A missing venv fails the
// calling test (gtest fatal failure); it never skips.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "genzi/core/atomic_file.h"
#include "test_paths.h"

namespace genzi::body::test_support {

inline void run_vposer_oracle(const std::string& arguments, const std::filesystem::path& dir) {
  const std::filesystem::path python = GENZI_ORACLE_PYTHON;
  ASSERT_TRUE(std::filesystem::exists(python))
      << "the oracle environment is missing (" << python << "): run scripts/setup-oracles.sh";
  const std::filesystem::path script = test::source_dir() / "tests/oracle/vposer_oracle.py";
  const std::filesystem::path log = dir / "oracle.log";
  std::string command = "'";
  command += python.string();
  command += "' '" + script.string() + "' " + arguments + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_EQ(status, 0) << command << "\n" << read_file(log);
}

}  // namespace genzi::body::test_support
