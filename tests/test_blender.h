#pragma once
// Blender, headless, on a result folder: scripts/blender-check.sh (Blender's own glTF importer reads
// scene_with_human.glb and finds the human where human.obj has it; smplx_blender.npz holds what the SMPL-X add-on
// reads). Debian's blender; scripts/install-deps.sh installs it. No blender fails the calling test, never skips.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_paths.h"
#include "test_shell.h"

namespace genzi::test {

// `result` is a results/rank_NN folder; Blender's output goes to dir/blender-check.log.
inline void expect_blender_opens(const std::filesystem::path& result, const std::filesystem::path& dir) {
  const std::string command =
      "timeout 300 " + quoted((source_dir() / "scripts/blender-check.sh").string()) + " " + quoted(result.string());
  const ShellRun run = run_logged(command, dir / "blender-check.log");
  EXPECT_EQ(run.status, 0) << "Blender does not open " << result << " as expected (no blender: scripts/install-deps.sh "
                           << "installs it):\n" << command << "\n" << run.output;
}

}  // namespace genzi::test
