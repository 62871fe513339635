// `genzi inpaint` in process (apps/genzi/cmd_inpaint.cpp is compiled into this test).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/image.h"
#include "test_command.h"
#include "test_errors.h"
#include "tiny_inpaint_pipeline.h"

namespace genzi {
namespace {
namespace fs = std::filesystem;

fs::path write_test_image(const fs::path& dir, int width, int height, int channels, const char* name) {
  Image8 image(width, height, channels);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::uint8_t((i * 37) % 251);
  write_image(dir / name, image);
  return dir / name;
}

void inpaint(std::vector<std::string> args) { test::run_command(add_inpaint_command, "inpaint", std::move(args)); }

TEST(InpaintCommand, DynamicWritesEveryImageThenTheRecord) {
  const fs::path dir = test::scratch_dir("imagine_inpaint_command_dynamic");
  const fs::path image = write_test_image(dir, 64, 64, 3, "view.png");
  inpaint({"--sd", test::tiny_inpaint_pipeline().string(), "--image", image.string(), "--dynamic", "--prompt",
           test::kTinyPipelinePrompt, "--negative", "blurry", "--out", (dir / "out").string(), "--steps", "6",
           "--mask-stop", "2", "--attention-side", "4", "--count", "2"});
  for (const char* file : {"inpaint_000.png", "inpaint_000_mask.png", "inpaint_000/mask_000.png",
                           "inpaint_000/mask_005.png", "inpaint_001.png", "inpaint_001/mask_005.png"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  }
  EXPECT_EQ(read_image(dir / "out/inpaint_001.png").width, 64);
  // Two inpaintings are consecutive draws of one generator, so they differ.
  EXPECT_NE(read_image(dir / "out/inpaint_000.png").data, read_image(dir / "out/inpaint_001.png").data);
  const nlohmann::json record = nlohmann::json::parse(read_file(dir / "out/inpaint.json"));
  EXPECT_EQ(record["mode"], "dynamic");
  EXPECT_EQ(record["model"]["kind"], "SD inpainting (other)");  // tiny widths: neither SD1.5 nor SD2
  EXPECT_EQ(record["model"]["dtype"], "fp32");
  EXPECT_FALSE(record["token_positions"].empty());
  EXPECT_EQ(record["inpaintings"].size(), 2u);
}

TEST(InpaintCommand, AFixedMaskIsDilatedAsAsked) {
  const fs::path dir = test::scratch_dir("imagine_inpaint_command_mask");
  const fs::path image = write_test_image(dir, 64, 64, 3, "view.png");
  Image8 mask(64, 64, 3);
  mask.at(30, 30, 0) = 255;
  write_image(dir / "mask.png", mask);
  inpaint({"--sd", test::tiny_inpaint_pipeline().string(), "--image", image.string(), "--mask", (dir / "mask.png").string(),
           "--dilate", "3", "--dilate-iterations", "2", "--prompt", "a woman", "--out", (dir / "out").string(),
           "--steps", "2"});
  const Image8 used = read_image(dir / "out/inpaint_000_mask.png");
  int painted = 0;
  for (std::uint8_t v : used.data) painted += v == 255;
  EXPECT_EQ(painted, 25);
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "out/inpaint.json"))["mode"], "mask");
}

TEST(InpaintCommand, BadInputIsNamedAndWritesNoRecord) {
  const fs::path dir = test::scratch_dir("imagine_inpaint_command_bad");
  const fs::path image = write_test_image(dir, 64, 64, 3, "view.png");
  const fs::path small = write_test_image(dir, 32, 32, 1, "small_mask.png");
  const std::string sd = test::tiny_inpaint_pipeline().string();
  const std::string out = (dir / "out").string();
  test::expect_error([&] { inpaint({"--sd", sd, "--image", image.string(), "--prompt", "a woman", "--out", out}); },
                     {"--dynamic", "--mask"});
  test::expect_error(
      [&] { inpaint({"--sd", sd, "--image", image.string(), "--mask", small.string(), "--prompt", "a woman", "--out", out}); },
      {"small_mask.png", "32x32", "64x64"});
  test::expect_error(
      [&] { inpaint({"--sd", sd, "--image", image.string(), "--dynamic", "--prompt", "a chair", "--out", out}); },
      {"prompt", "person"});
  test::expect_error([&] {
    inpaint({"--sd", sd, "--image", image.string(), "--dynamic", "--prompt", "a woman", "--out", out, "--dtype", "fp16"});
  }, {"--dtype", "CUDA"});
  test::expect_error([&] {
    inpaint({"--sd", (dir / "missing").string(), "--image", image.string(), "--dynamic", "--prompt", "a woman", "--out", out});
  }, {"missing"});
  EXPECT_FALSE(fs::exists(dir / "out/inpaint.json"));
}

}  // namespace
}  // namespace genzi
