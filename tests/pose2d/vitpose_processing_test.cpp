#include "genzi/pose2d/vitpose_processing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "genzi/core/error.h"
#include "raw_arrays.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::pose2d {
namespace {

class VitPoseProcessingOracle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratch_dir("vitpose_processing_oracle");
    test::run_pose_oracle("vitpose_processing_oracle.py", "'" + dir_.string() + "'", dir_);
  }
  static std::filesystem::path dir_;
};
std::filesystem::path VitPoseProcessingOracle::dir_;

TEST_F(VitPoseProcessingOracle, PixelValuesMatchTheProcessor) {
  ASSERT_TRUE(std::filesystem::exists(dir_ / "manifest.json")) << "the oracle did not run";
  const auto manifest = test::read_manifest(dir_);
  for (const auto& c : manifest.at("preprocessing")) {
    SCOPED_TRACE(c.at("name").get<std::string>());
    const VitPoseProcessingConfig config = read_vitpose_processing_config(dir_ / c.at("config_dir").get<std::string>());
    const Image8 image = test::read_raw_image(dir_, c.at("image"));
    const auto matrices = test::read_raw<float>(dir_, c.at("matrices"));
    const auto expected = test::read_raw<float>(dir_, c.at("pixel_values"));
    const std::size_t per_box = std::size_t(3) * config.width * config.height;
    ASSERT_EQ(expected.size(), per_box * c.at("boxes").size());
    for (std::size_t b = 0; b < c.at("boxes").size(); ++b) {
      const auto box = test::box_of(c.at("boxes")[b]);
      const auto matrix = vitpose_warp_matrix(box_to_center_and_scale(box, config.width, config.height), config.width, config.height);
      for (int i = 0; i < 6; ++i) EXPECT_EQ(matrix[i], matrices[b * 6 + i]) << "box " << b << " entry " << i;
      const auto values = vitpose_pixel_values(image, box, config);
      ASSERT_EQ(values.size(), per_box);
      // Same sampling rule (scipy's order-1 spline, "constant" border, round half up) and the same float
      // steps: every value, border included, agrees to float rounding.
      double worst = 0;
      int off = 0;
      for (std::size_t i = 0; i < per_box; ++i) {
        const double d = std::abs(double(values[i]) - expected[b * per_box + i]);
        worst = std::max(worst, d);
        off += d > 1e-4;
      }
      EXPECT_EQ(off, 0) << "box " << b << ": worst difference " << worst;
      EXPECT_LE(worst, 1e-6) << "box " << b;  // bit-exact when written
    }
  }
}

TEST_F(VitPoseProcessingOracle, ConfigIsReadFromPreprocessorConfig) {
  ASSERT_TRUE(std::filesystem::exists(dir_ / "manifest.json")) << "the oracle did not run";
  const VitPoseProcessingConfig config = read_vitpose_processing_config(dir_ / "custom");
  EXPECT_EQ(config.width, 120);
  EXPECT_EQ(config.height, 160);
  EXPECT_DOUBLE_EQ(config.image_mean[1], 0.4);
  EXPECT_DOUBLE_EQ(config.image_std[2], 0.3);
  EXPECT_DOUBLE_EQ(config.rescale_factor, 1.0 / 255.0);
}

TEST_F(VitPoseProcessingOracle, DecodedKeypointsMatchPostProcessPoseEstimation) {
  ASSERT_TRUE(std::filesystem::exists(dir_ / "manifest.json")) << "the oracle did not run";
  const auto manifest = test::read_manifest(dir_);
  for (const auto& c : manifest.at("postprocessing")) {
    SCOPED_TRACE(c.at("name").get<std::string>());
    const auto& shape = c.at("heatmaps").at("shape");
    const int k = shape[1], h = shape[2], w = shape[3];
    const auto heatmaps = test::read_raw<float>(dir_, c.at("heatmaps"));
    const auto expected_xy = test::read_raw<float>(dir_, c.at("keypoints"));
    const auto expected_score = test::read_raw<float>(dir_, c.at("scores"));
    const CenterScale box = box_to_center_and_scale(test::box_of(c.at("box")), 192, 256);
    const auto keypoints = vitpose_decode_heatmaps(heatmaps, k, h, w, box, c.at("kernel_size").get<int>());
    ASSERT_EQ(int(keypoints.size()), k);
    for (int i = 0; i < k; ++i) {
      EXPECT_NEAR(keypoints[i].x, expected_xy[i * 2], 0.5) << "keypoint " << i;
      EXPECT_NEAR(keypoints[i].y, expected_xy[i * 2 + 1], 0.5) << "keypoint " << i;
      EXPECT_NEAR(keypoints[i].score, expected_score[i], 1e-4) << "keypoint " << i;
      // Far tighter in practice (8e-6 px when written): the same float32 steps; only the 2x2 inverse is
      // written out instead of LAPACK's.
      EXPECT_NEAR(keypoints[i].x, expected_xy[i * 2], 1e-3) << "keypoint " << i;
      EXPECT_NEAR(keypoints[i].y, expected_xy[i * 2 + 1], 1e-3) << "keypoint " << i;
    }
  }
}

TEST(VitPoseProcessing, BoxIsWidenedToTheModelAspectRatio) {
  // 100 x 100 box, model 192 x 256 (w/h = 0.75): the height grows to 133.3, nothing shrinks.
  const CenterScale tall = box_to_center_and_scale({10, 20, 100, 100}, 192, 256);
  EXPECT_FLOAT_EQ(tall.center[0], 60.0f);
  EXPECT_FLOAT_EQ(tall.center[1], 70.0f);
  EXPECT_NEAR(tall.scale[0], 100.0 / 200 * 1.25, 1e-6);
  EXPECT_NEAR(tall.scale[1], 100.0 / 0.75 / 200 * 1.25, 1e-6);
  const CenterScale wide = box_to_center_and_scale({0, 0, 30, 100}, 192, 256);
  EXPECT_NEAR(wide.scale[0], 75.0 / 200 * 1.25, 1e-6);
  EXPECT_NEAR(wide.scale[1], 100.0 / 200 * 1.25, 1e-6);
}

TEST(VitPoseProcessing, WarpMapsTheBoxCentreToTheCropCentre) {
  const CenterScale box = box_to_center_and_scale({40, 30, 100, 150}, 192, 256);
  const auto m = vitpose_warp_matrix(box, 192, 256);
  EXPECT_NEAR(m[0] * box.center[0] + m[2], 191 / 2.0, 1e-3);
  EXPECT_NEAR(m[4] * box.center[1] + m[5], 255 / 2.0, 1e-3);
}

TEST(VitPoseProcessing, WarpOutsideTheImageIsZero) {
  Image8 image(4, 4, 3, 200);
  // Identity crop shifted by 10 pixels: everything samples outside the image.
  const Image8 out = vitpose_warp(image, {1, 0, 10, 0, 1, 10}, 4, 4);
  for (auto v : out.data) EXPECT_EQ(v, 0);
  const Image8 same = vitpose_warp(image, {1, 0, 0, 0, 1, 0}, 4, 4);
  for (auto v : same.data) EXPECT_EQ(v, 200);
}

TEST(VitPoseProcessing, MissingConfigGivesDefaultsAndBadOneNamesTheField) {
  const auto dir = test::scratch_dir("vitpose_config");
  const VitPoseProcessingConfig defaults = read_vitpose_processing_config(dir);
  EXPECT_EQ(defaults.width, 192);
  EXPECT_EQ(defaults.height, 256);
  EXPECT_DOUBLE_EQ(defaults.image_mean[0], 0.485);
  std::ofstream(dir / "preprocessor_config.json") << R"({"image_mean": [0.5, 0.5]})";
  try {
    read_vitpose_processing_config(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().field, "image_mean");
    EXPECT_NE(e.context().file.find("preprocessor_config.json"), std::string::npos);
  }
  std::ofstream(dir / "preprocessor_config.json") << R"({"do_affine_transform": false})";
  EXPECT_THROW(read_vitpose_processing_config(dir), Error);
}

}  // namespace
}  // namespace genzi::pose2d
