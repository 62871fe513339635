#pragma once
// A tiny random-weight diffusers inpainting pipeline folder (tests/oracle/sd_inpaint_oracle.py, 64² images,
// 8² latents with 4² cross-attention layers), made once per test process.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::test {

inline constexpr const char* kTinyPipelinePrompt = "a woman sitting on a chair, photo";
inline constexpr int kTinyAttentionSide = 4;

inline const std::filesystem::path& tiny_inpaint_pipeline() {
  static const std::filesystem::path dir = scratch_dir("imagine_tiny_sd_pipeline");
  static bool made = false;
  if (!made) {
    run_oracle("sd_inpaint_oracle.py",
               fmt::format("--out '{}' --prompt '{}' --negative 'blurry' --steps 2 --side {}", dir.string(),
                           kTinyPipelinePrompt, kTinyAttentionSide),
               dir);
    made = !::testing::Test::HasFatalFailure();
  }
  static const std::filesystem::path pipeline = dir / "pipeline";
  return pipeline;
}

}  // namespace genzi::test
