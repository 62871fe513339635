#pragma once
// The Khronos glTF validator on an exported file: tests/oracle/validate_gltf.mjs, run by the node on PATH with the
// gltf-validator package that scripts/setup-oracles.sh installs into .node-oracles/. A missing validator fails the
// calling test (gtest fatal failure), as a missing oracle venv does (test_oracle.h); it never skips.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

#include "genzi/core/atomic_file.h"
#include "test_paths.h"

namespace genzi::test {

// True when `node` is an executable on PATH.
inline bool node_on_path() {
  const char* path_env = std::getenv("PATH");
  std::istringstream dirs(path_env == nullptr ? "/usr/bin" : path_env);
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && std::filesystem::exists(std::filesystem::path(dir) / "node")) return true;
  return false;
}

// Validates `file`; fails with the validator's report (issue codes, messages, JSON pointers) when it has errors.
// Warnings, infos and hints are allowed. The report goes to dir/<file name>.validator.log, its counts to stdout.
inline void expect_valid_gltf(const std::filesystem::path& file, const std::filesystem::path& dir) {
  const std::filesystem::path package = source_dir() / ".node-oracles/node_modules/gltf-validator/package.json";
  ASSERT_TRUE(node_on_path()) << "node is not on PATH, so the glTF validator cannot run: run scripts/install-deps.sh "
                                 "and scripts/setup-oracles.sh";
  ASSERT_TRUE(std::filesystem::exists(package))
      << "the glTF validator is missing (" << package << "): run scripts/setup-oracles.sh";
  const std::filesystem::path script = source_dir() / "tests/oracle/validate_gltf.mjs";
  const std::filesystem::path log = dir / (file.filename().string() + ".validator.log");
  const std::string command =
      "timeout 120 node '" + script.string() + "' '" + file.string() + "' > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  const std::string report = std::filesystem::exists(log) ? read_file(log) : "(no output)";
  std::cout << report.substr(0, report.find('\n')) << "\n";
  EXPECT_EQ(status, 0) << "the Khronos glTF validator found errors in " << file << " (or could not run):\n"
                       << command << "\n" << report;
}

}  // namespace genzi::test
