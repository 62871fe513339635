#pragma once
// Running a Python reference script (tests/oracle/<script>) in the oracle venv that scripts/setup-oracles.sh
// builds. A missing venv or a failing script fails the calling test (gtest fatal failure); it never skips.
// Test targets that include this define GENZI_ORACLE_PYTHON (and GENZI_POSE_ORACLE_PYTHON for the pose oracles,
// whose newer transformers lives in a second venv: tests/oracle/requirements-pose.txt).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "genzi/core/atomic_file.h"
#include "test_paths.h"
#include "test_shell.h"

namespace genzi::test {

// Runs `python tests/oracle/<script> <arguments>` with its output in dir/oracle.log. The Hugging Face
// libraries are kept offline and away from the user's cache: everything they write stays in `dir`.
inline void run_oracle_with(const std::filesystem::path& python, const std::string& script, const std::string& arguments,
                            const std::filesystem::path& dir) {
  ASSERT_TRUE(std::filesystem::exists(python))
      << "the oracle environment is missing (" << python << "): run scripts/setup-oracles.sh";
  const std::string command = "HF_HUB_OFFLINE=1 TRANSFORMERS_OFFLINE=1 HF_HOME=" + quoted((dir / "hf-home").string()) +
                              " " + quoted(python.string()) + " " +
                              quoted((source_dir() / "tests/oracle" / script).string()) + " " + arguments;
  const ShellRun run = run_logged(command, dir / "oracle.log");
  ASSERT_EQ(run.status, 0) << command << "\n" << run.output;
}

#ifdef GENZI_ORACLE_PYTHON
inline void run_oracle(const std::string& script, const std::string& arguments, const std::filesystem::path& dir) {
  run_oracle_with(GENZI_ORACLE_PYTHON, script, arguments, dir);
}
#endif

#ifdef GENZI_POSE_ORACLE_PYTHON
inline void run_pose_oracle(const std::string& script, const std::string& arguments, const std::filesystem::path& dir) {
  run_oracle_with(GENZI_POSE_ORACLE_PYTHON, script, arguments, dir);
}
#endif

}  // namespace genzi::test
