#include "genzi/pose2d/estimator.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include <cmath>

#include "genzi/core/error.h"
#include "genzi/pose2d/heatmap_top_down_estimator.h"

namespace genzi::pose2d {
namespace {

TEST(Estimator, LayoutFollowsTheKeypointCount) {
  EXPECT_EQ(layout_for_keypoint_count(17, "m"), "coco17");
  EXPECT_EQ(layout_for_keypoint_count(26, "m"), "halpe26");
  EXPECT_EQ(layout_for_keypoint_count(68, "m"), "halpe68");
  EXPECT_EQ(layout_for_keypoint_count(133, "m"), "coco_wholebody133");
  try {
    layout_for_keypoint_count(21, "hand.onnx");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "hand.onnx");
    EXPECT_EQ(e.context().value, "21");
  }
}

// A network whose heatmaps have one symmetric peak per keypoint at a known cell: DARK leaves a symmetric peak
// where it is, so the keypoint lands exactly on that cell's image position.
TEST(HeatmapTopDownEstimator, RunsTheNetworkOnTheCropAndDecodesItsHeatmaps) {
  const int k = 17, h = 64, w = 48;
  Image8 image(320, 240, 3);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::uint8_t((i * 7) % 251);
  const std::array<double, 4> box{40, 30, 140, 180};
  at::Tensor seen;
  auto network = [&](const at::Tensor& pixel_values) {
    seen = pixel_values.clone();
    at::Tensor maps = torch::zeros({1, k, h, w});
    for (int i = 0; i < k; ++i) {
      const int px = 5 + 2 * i, py = 10 + 3 * i;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          maps[0][i][y][x] = std::exp(-((x - px) * (x - px) + (y - py) * (y - py)) / 8.0);
        }
      }
    }
    return maps;
  };
  HeatmapTopDownEstimator estimator(network, VitPoseProcessingConfig{}, "coco17", "fake");
  const PoseDetection detection = estimator.estimate(image, box);
  EXPECT_EQ(detection.layout, "coco17");
  EXPECT_EQ(detection.box, box);
  ASSERT_EQ(detection.keypoints.size(), std::size_t(k));

  ASSERT_TRUE(seen.defined());
  EXPECT_EQ(seen.sizes(), (std::vector<int64_t>{1, 3, 256, 192}));
  const auto expected = vitpose_pixel_values(image, {40, 30, 100, 150}, VitPoseProcessingConfig{});
  EXPECT_TRUE(torch::equal(seen.flatten(), torch::from_blob(const_cast<float*>(expected.data()), {long(expected.size())})));

  const CenterScale cs = box_to_center_and_scale({40, 30, 100, 150}, 192, 256);
  const double full_w = cs.scale[0] * 200.0, full_h = cs.scale[1] * 200.0;
  for (int i = 0; i < k; ++i) {
    const int px = 5 + 2 * i, py = 10 + 3 * i;
    EXPECT_NEAR(detection.keypoints[i].x, px * full_w / (w - 1) + cs.center[0] - full_w / 2, 1e-3) << i;
    EXPECT_NEAR(detection.keypoints[i].y, py * full_h / (h - 1) + cs.center[1] - full_h / 2, 1e-3) << i;
    EXPECT_NEAR(detection.keypoints[i].score, 1.0, 1e-6);
  }
  EXPECT_EQ(estimator.describe().at("layout"), "coco17");
}

TEST(HeatmapTopDownEstimator, WrongKeypointCountNamesTheModel) {
  auto network = [](const at::Tensor&) { return torch::rand({1, 26, 64, 48}); };
  HeatmapTopDownEstimator estimator(network, VitPoseProcessingConfig{}, "coco17", "vitpose-base");
  try {
    estimator.estimate(Image8(64, 64, 3, 10), {5, 5, 40, 60});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "vitpose-base");
    EXPECT_EQ(e.context().value, "26");
  }
  EXPECT_THROW(HeatmapTopDownEstimator(network, VitPoseProcessingConfig{}, "coco18"), Error);
}

}  // namespace
}  // namespace genzi::pose2d
