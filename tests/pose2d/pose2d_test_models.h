#pragma once
// The tiny pose models the loader and command tests run, generated once per test process: 17-keypoint
// ViTPose folders (tests/oracle/pose2d_models_oracle.py: plain/ with a preprocessor_config.json, moe/ a
// two-expert ViTPose+) and the ONNX oracle's models (onnx_pose_oracle.py: simcc.onnx with 17 keypoints on a
// 48x64 input, heatmap.onnx with 26).
#include <filesystem>
#include <string>

#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::test {

inline std::filesystem::path run_pose_models_oracle(const std::string& script, const std::string& name) {
  const std::filesystem::path dir = scratch_dir(name);
  run_pose_oracle(script, "'" + dir.string() + "'", dir);
  return dir;
}

inline const std::filesystem::path& vitpose_models_dir() {
  static const std::filesystem::path dir = run_pose_models_oracle("pose2d_models_oracle.py", "pose2d_vitpose_models");
  return dir;
}

inline const std::filesystem::path& onnx_models_dir() {
  static const std::filesystem::path dir = run_pose_models_oracle("onnx_pose_oracle.py", "pose2d_onnx_models");
  return dir;
}

}  // namespace genzi::test
