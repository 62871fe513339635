// `genzi pose2d` run in process (apps/genzi/cmd_pose2d.cpp is compiled into this test).
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/image.h"
#include "genzi/lift/keypoints.h"
#include "genzi/pose2d/estimator_loader.h"
#include "pose2d_test_models.h"
#include "commands.h"
#include "test_command.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::pose2d {
namespace {

namespace fs = std::filesystem;

class Pose2dCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratch_dir("pose2d_command");
    Image8 image(100, 140, 3);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < 3; ++c) image.at(x, y, c) = std::uint8_t((x * 5 + y * 3 + c * 70 + (x * y) % 13) % 256);
    image_ = dir_ / "image.png";
    write_image(image_, image);
    image_pixels_ = read_image(image_);
  }

  void run(std::vector<std::string> args) { test::run_command(add_pose2d_command, "pose2d", std::move(args)); }

  void expect_keypoints_of(const fs::path& kp, const fs::path& model, const std::array<double, 4>& box,
                           const EstimatorOptions& options = {}) {
    const lift::KeypointFile file = lift::read_keypoints_json(kp);
    const PoseDetection expected = load_estimator(model, options)->estimate(image_pixels_, box);
    EXPECT_EQ(file.layout, expected.layout);
    ASSERT_EQ(file.hypotheses.size(), 1u);
    ASSERT_EQ(file.hypotheses[0].views.size(), 1u);
    const auto& keypoints = file.hypotheses[0].views[0].keypoints;
    ASSERT_EQ(keypoints.size(), expected.keypoints.size());
    int negative = 0;
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
      EXPECT_DOUBLE_EQ(keypoints[i].x, expected.keypoints[i].x) << i;
      EXPECT_DOUBLE_EQ(keypoints[i].y, expected.keypoints[i].y) << i;
      // keypoints.json holds scores >= 0: a negative heatmap maximum is written as 0.
      EXPECT_DOUBLE_EQ(keypoints[i].score, std::max(0.0, expected.keypoints[i].score)) << i;
      negative += expected.keypoints[i].score < 0;
    }
    const nlohmann::json record = nlohmann::json::parse(read_file(kp)).at("pose2d");
    EXPECT_EQ(record.at("negative_scores_set_to_0"), negative);
    EXPECT_EQ(record.at("box").get<std::vector<double>>(), std::vector<double>(box.begin(), box.end()));
  }

  fs::path dir_;
  fs::path image_;
  Image8 image_pixels_;
};

TEST_F(Pose2dCommand, VitPoseFolderWithABoxWritesKeypointsAndAnOverlay) {
  const fs::path model = test::vitpose_models_dir() / "plain";
  const fs::path kp = dir_ / "kp.json", overlay = dir_ / "overlay.png";
  run({"--model", model.string(), "--image", image_.string(), "--box", "10,20.5,80,130", "--out", kp.string(),
       "--overlay", overlay.string()});
  expect_keypoints_of(kp, model, {10, 20.5, 80, 130});
  const nlohmann::json record = nlohmann::json::parse(read_file(kp)).at("pose2d");
  EXPECT_EQ(record.at("box_from"), "box");
  EXPECT_EQ(record.at("model").at("architecture"), "ViTPose");
  EXPECT_EQ(record.at("model").at("folder"), model.string());
  const Image8 drawn = read_image(overlay);
  EXPECT_EQ(drawn.width, 100);
  EXPECT_EQ(drawn.height, 140);
  EXPECT_NE(drawn.data, image_pixels_.data);
}

TEST_F(Pose2dCommand, MaskGivesTheMasksBoxAndNoBoxTheWholeImage) {
  Image8 mask(100, 140, 1, 0);
  for (int y = 30; y < 101; ++y)
    for (int x = 12; x < 61; ++x) mask.at(x, y) = 255;
  write_image(dir_ / "mask.png", mask);
  const fs::path model = test::vitpose_models_dir() / "moe";
  const fs::path kp = dir_ / "kp.json";
  run({"--model", model.string(), "--image", image_.string(), "--mask", (dir_ / "mask.png").string(), "--out",
       kp.string(), "--dataset-index", "1"});
  EstimatorOptions expert;
  expert.dataset_index = 1;
  expect_keypoints_of(kp, model, {12, 30, 61, 101}, expert);
  EXPECT_EQ(nlohmann::json::parse(read_file(kp)).at("pose2d").at("model").at("dataset_index"), 1);

  run({"--model", model.string(), "--image", image_.string(), "--out", kp.string()});
  expect_keypoints_of(kp, model, {0, 0, 100, 140});
  EXPECT_EQ(nlohmann::json::parse(read_file(kp)).at("pose2d").at("box_from"), "image");
}

TEST_F(Pose2dCommand, OnnxModelWithItsInputSize) {
  const fs::path model = test::onnx_models_dir() / "simcc.onnx";
  const fs::path kp = dir_ / "kp.json", overlay = dir_ / "o.png";
  run({"--model", model.string(), "--image", image_.string(), "--box", "5,5,90,135", "--input-size", "48x64",
       "--out", kp.string(), "--overlay", overlay.string()});
  EstimatorOptions options;
  options.onnx_input_width = 48;
  options.onnx_input_height = 64;
  expect_keypoints_of(kp, model, {5, 5, 90, 135}, options);
  EXPECT_EQ(read_image(overlay).width, 100);
  // A forced layout is checked against the graph's keypoint count.
  EXPECT_THROW(run({"--model", model.string(), "--image", image_.string(), "--input-size", "48x64", "--layout",
                    "halpe26", "--out", kp.string()}),
               Error);
}

TEST_F(Pose2dCommand, BadInputsNameTheFlagOrFile) {
  const std::string model = (test::vitpose_models_dir() / "plain").string();
  const std::string kp = (dir_ / "kp.json").string();
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{"--model", model, "--image", image_.string(), "--out", kp};
    args.insert(args.end(), extra.begin(), extra.end());
    return [this, args] { run(args); };
  };
  test::expect_error(with({"--box", "1,2,3"}), {"--box", "1,2,3", "x0,y0,x1,y1"});
  test::expect_error(with({"--box", "1,2,3,4,5"}), {"--box"});
  test::expect_error(with({"--box", "50,20,10,90"}), {"--box", "empty"});
  test::expect_error(with({"--box", "200,10,300,90"}), {"--box", "outside the image", "100x140"});
  Image8 empty(100, 140, 1, 0);
  write_image(dir_ / "empty.png", empty);
  test::expect_error(with({"--mask", (dir_ / "empty.png").string()}), {"empty.png"});
  write_image(dir_ / "small.png", Image8(10, 10, 1, 255));
  test::expect_error(with({"--mask", (dir_ / "small.png").string()}), {"small.png", "10x10", "100x140"});
  test::expect_error(with({"--box", "1,2,30,40", "--mask", (dir_ / "small.png").string()}), {"--box", "--mask"});
  test::expect_error(with({"--input-size", "48x64"}), {"--input-size", ".onnx"});
  test::expect_error(with({"--layout", "coco18"}), {"--layout", "coco18"});
  test::expect_error([&] { run({"--model", (dir_ / "nothing").string(), "--image", image_.string(), "--out", kp}); },
                     {"nothing", "does not exist"});
  test::expect_error([&] { run({"--model", model, "--image", (dir_ / "nope.png").string(), "--out", kp}); },
                     {"nope.png"});
  const std::string onnx = (test::onnx_models_dir() / "simcc.onnx").string();
  test::expect_error([&] { run({"--model", onnx, "--image", image_.string(), "--input-size", "48by64", "--out", kp}); },
                     {"--input-size", "48by64"});
  EXPECT_FALSE(fs::exists(kp));
}

}  // namespace
}  // namespace genzi::pose2d
