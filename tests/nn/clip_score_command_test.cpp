// `genzi clip-score` in process (apps/genzi/cmd_clip_score.cpp is compiled into this test).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clip_oracle_outputs.h"
#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "test_command.h"
#include "test_errors.h"

namespace genzi {
namespace {
namespace fs = std::filesystem;

void clip_score(std::vector<std::string> args) { test::run_command(add_clip_score_command, "clip-score", std::move(args)); }

TEST(ClipScoreCommand, ScoresTheImagesAsTransformersDoes) {
  const fs::path clip = test::clip_oracle_dir() / "clip";
  const nlohmann::json reference = nlohmann::json::parse(read_file(clip / "score.json"))["scores"][0];
  const fs::path out = test::scratch_dir("nn_clip_score_command") / "score.json";
  clip_score({"--clip", clip.string(), "--image", (test::clip_oracle_dir() / "image_landscape.png").string(), "--image",
              (test::clip_oracle_dir() / "image_portrait.png").string(), "--text", reference["prompt"], "--json",
              out.string()});
  const nlohmann::json record = nlohmann::json::parse(read_file(out));
  EXPECT_NEAR(record["score"].get<double>(), reference["score"].get<double>(), 1e-4);
  ASSERT_EQ(record["images"].size(), 2u);
  EXPECT_NEAR(record["images"][1]["cosine"].get<double>(), reference["cosines"][1].get<double>(), 1e-4);
  EXPECT_NE(record["model"]["kind"].get<std::string>().find("CLIP"), std::string::npos);
  EXPECT_EQ(record["text"], reference["prompt"]);
}

TEST(ClipScoreCommand, AMissingImageIsNamed) {
  const fs::path clip = test::clip_oracle_dir() / "clip";
  test::expect_error([&] { clip_score({"--clip", clip.string(), "--image", "/nonexistent/view.png", "--text", "a man"}); },
                     {"/nonexistent/view.png"});
}

}  // namespace
}  // namespace genzi
