#pragma once
// The Khronos glTF validator on an exported file: tests/oracle/validate_gltf.mjs, run by the node on PATH with the
// gltf-validator package that scripts/setup-oracles.sh installs into .node-oracles/. A missing validator fails the
// calling test (gtest fatal failure), as a missing oracle venv does (test_oracle.h); it never skips.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "test_paths.h"
#include "test_shell.h"

namespace genzi::test {

// Validates `file`; fails with the validator's report (issue codes, messages, JSON pointers) when it has errors.
// Warnings, infos and hints are allowed. The report goes to dir/<file name>.validator.log, its counts to stdout.
inline void expect_valid_gltf(const std::filesystem::path& file, const std::filesystem::path& dir) {
  const std::filesystem::path package = source_dir() / ".node-oracles/node_modules/gltf-validator/package.json";
  ASSERT_FALSE(find_on_path({"node"}).empty()) << "node is not on PATH, so the glTF validator cannot run: run scripts/install-deps.sh "
                                 "and scripts/setup-oracles.sh";
  ASSERT_TRUE(std::filesystem::exists(package))
      << "the glTF validator is missing (" << package << "): run scripts/setup-oracles.sh";
  const std::string command =
      "timeout 120 node " + quoted((source_dir() / "tests/oracle/validate_gltf.mjs").string()) + " " + quoted(file.string());
  const ShellRun run = run_logged(command, dir / (file.filename().string() + ".validator.log"));
  std::cout << run.output.substr(0, run.output.find('\n')) << "\n";
  EXPECT_EQ(run.status, 0) << "the Khronos glTF validator found errors in " << file << " (or could not run):\n"
                           << command << "\n" << run.output;
}

}  // namespace genzi::test
