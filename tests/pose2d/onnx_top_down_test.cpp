#include "genzi/pose2d/onnx_top_down.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "genzi/core/error.h"
#include "raw_arrays.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::pose2d {
namespace {

class OnnxPoseOracle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratch_dir("onnx_pose_oracle");
    test::run_pose_oracle("onnx_pose_oracle.py", "'" + dir_.string() + "'", dir_);
  }
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(dir_ / "manifest.json")) << "the oracle did not run";
    manifest_ = test::read_manifest(dir_);
    config_.input_width = manifest_.at("input_width");
    config_.input_height = manifest_.at("input_height");
    input_ = test::read_raw<float>(dir_, manifest_.at("input"));
    crop_ = mmpose_top_down_crop(test::box_of(manifest_.at("box")), config_.input_width, config_.input_height);
  }
  static void expect_close(const std::vector<float>& actual, const std::vector<float>& expected, double tolerance) {
    ASSERT_EQ(actual.size(), expected.size());
    double worst = 0;
    for (std::size_t i = 0; i < actual.size(); ++i) worst = std::max(worst, std::abs(double(actual[i]) - expected[i]));
    EXPECT_LE(worst, tolerance);
  }
  static void expect_keypoints(const std::vector<lift::Keypoint2d>& actual, const std::vector<float>& expected) {
    ASSERT_EQ(actual.size() * 3, expected.size());
    for (std::size_t i = 0; i < actual.size(); ++i) {
      EXPECT_NEAR(actual[i].x, expected[i * 3], 1e-3) << "keypoint " << i;
      EXPECT_NEAR(actual[i].y, expected[i * 3 + 1], 1e-3) << "keypoint " << i;
      EXPECT_NEAR(actual[i].score, expected[i * 3 + 2], 1e-5) << "keypoint " << i;
    }
  }

  static std::filesystem::path dir_;
  nlohmann::json manifest_;
  OnnxTopDownConfig config_;
  std::vector<float> input_;
  TopDownCrop crop_;
};
std::filesystem::path OnnxPoseOracle::dir_;

TEST_F(OnnxPoseOracle, SimccOutputsMatchOnnxruntimeAndDecodeAsMmpose) {
  const auto& c = manifest_.at("simcc");
  OnnxTopDownEstimator estimator(dir_ / c.at("model").get<std::string>(), config_);
  EXPECT_TRUE(estimator.is_simcc());
  EXPECT_EQ(estimator.layout(), "coco17");
  const auto outputs = estimator.run(input_);
  ASSERT_EQ(outputs.size(), 2u);
  EXPECT_EQ(outputs[0].shape, (std::vector<int>{1, 17, 96}));
  const auto expected_x = test::read_raw<float>(dir_, c.at("simcc_x"));
  const auto expected_y = test::read_raw<float>(dir_, c.at("simcc_y"));
  expect_close(outputs[0].values, expected_x, 1e-4);
  expect_close(outputs[1].values, expected_y, 1e-4);
  // Decoded from onnxruntime's outputs (OpenCV's agree to 1e-4, which could move an argmax between near-ties).
  expect_keypoints(decode_simcc(expected_x, expected_y, 17, 2.0, SimccScore::kMin, crop_),
                   test::read_raw<float>(dir_, c.at("keypoints_min")));
  expect_keypoints(decode_simcc(expected_x, expected_y, 17, 2.0, SimccScore::kMean, crop_),
                   test::read_raw<float>(dir_, c.at("keypoints_mean")));
  const auto from_opencv = decode_simcc(outputs[0].values, outputs[1].values, 17, 2.0, SimccScore::kMin, crop_);
  const auto expected_min = test::read_raw<float>(dir_, c.at("keypoints_min"));
  int same = 0;
  for (int i = 0; i < 17; ++i) same += std::abs(from_opencv[i].x - expected_min[i * 3]) < 1e-3;
  EXPECT_GE(same, 16);
}

TEST_F(OnnxPoseOracle, HeatmapOutputsMatchOnnxruntimeAndDecodeAsMmpose) {
  const auto& c = manifest_.at("heatmap");
  OnnxTopDownEstimator estimator(dir_ / c.at("model").get<std::string>(), config_);
  EXPECT_FALSE(estimator.is_simcc());
  EXPECT_EQ(estimator.layout(), "halpe26");
  const auto outputs = estimator.run(input_);
  ASSERT_EQ(outputs.size(), 1u);
  EXPECT_EQ(outputs[0].shape, (std::vector<int>{1, 26, 16, 12}));
  const auto expected = test::read_raw<float>(dir_, c.at("heatmaps"));
  expect_close(outputs[0].values, expected, 1e-4);
  expect_keypoints(decode_heatmaps(expected, 26, 16, 12, crop_), test::read_raw<float>(dir_, c.at("keypoints")));
  EXPECT_EQ(estimator.describe().at("decode").at("kind"), "heatmap");
}

TEST_F(OnnxPoseOracle, EstimateCropsRunsAndDecodes) {
  OnnxTopDownEstimator estimator(dir_ / "simcc.onnx", config_);
  Image8 image(160, 200, 3);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::uint8_t((i * 13) % 256);
  const std::array<double, 4> box = test::box_of(manifest_.at("box"));
  const PoseDetection detection = estimator.estimate(image, box);
  EXPECT_EQ(detection.layout, "coco17");
  EXPECT_EQ(detection.box, box);
  // The same as running the graph on the crop by hand and decoding it.
  const auto outputs = estimator.run(estimator.input_for(image, crop_));
  const auto expected = decode_simcc(outputs[0].values, outputs[1].values, 17, 2.0, SimccScore::kMin, crop_);
  ASSERT_EQ(detection.keypoints.size(), 17u);
  for (int i = 0; i < 17; ++i) {
    EXPECT_DOUBLE_EQ(detection.keypoints[i].x, expected[i].x);
    EXPECT_DOUBLE_EQ(detection.keypoints[i].y, expected[i].y);
    // Inside the padded crop (or -1 marked, mapped to just outside its corner).
    EXPECT_GE(detection.keypoints[i].x, crop_.center[0] - crop_.size[0] / 2 - crop_.size[0] / 48);
    EXPECT_LE(detection.keypoints[i].x, crop_.center[0] + crop_.size[0] / 2);
  }
  // The crop normalises with mmpose's RGB mean and std: a uniform image gives uniform planes.
  const auto flat = estimator.input_for(Image8(160, 200, 3, 100), mmpose_top_down_crop({40, 40, 120, 160}, 48, 64));
  EXPECT_NEAR(flat[0], (100 - 123.675) / 58.395, 1e-6);
  EXPECT_NEAR(flat[48 * 64 * 2 + 100], (100 - 103.53) / 57.375, 1e-6);
}

TEST(OnnxTopDown, UnreadableGraphNamesTheFile) {
  const auto dir = test::scratch_dir("onnx_bad");
  EXPECT_THROW(OnnxTopDownEstimator(dir / "missing.onnx", {}), Error);
  std::ofstream(dir / "garbage.onnx") << "not a protobuf";
  try {
    OnnxTopDownEstimator(dir / "garbage.onnx", {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(e.context().file.find("garbage.onnx"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("OpenCV"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace genzi::pose2d
