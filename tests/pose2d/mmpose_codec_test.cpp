#include "genzi/pose2d/mmpose_codec.h"

#include <gtest/gtest.h>

namespace genzi::pose2d {
namespace {

TEST(MmposeCodec, CropCentresThePaddedAspectFixedBox) {
  // 60 x 120 box, input 48 x 64 (w/h 0.75): padded 75 x 150, widened to 112.5 x 150.
  const TopDownCrop crop = mmpose_top_down_crop({30, 20, 90, 140}, 48, 64);
  EXPECT_DOUBLE_EQ(crop.center[0], 60);
  EXPECT_DOUBLE_EQ(crop.center[1], 80);
  EXPECT_DOUBLE_EQ(crop.size[0], 112.5);
  EXPECT_DOUBLE_EQ(crop.size[1], 150);
  const auto& m = crop.matrix;
  EXPECT_DOUBLE_EQ(m[0] * 60 + m[2], 24);  // centre -> input centre
  EXPECT_DOUBLE_EQ(m[4] * 80 + m[5], 32);
  EXPECT_NEAR(m[0] * (60 - 56.25) + m[2], 0, 1e-12);  // left edge of the widened box -> 0
  EXPECT_NEAR(m[4] * (80 + 75) + m[5], 64, 1e-12);    // bottom edge -> H
  // Back to the image inverts the matrix.
  const auto p = crop_to_image(crop, 10, 50, 0.5);
  EXPECT_NEAR(m[0] * p.x + m[2], 10, 1e-9);
  EXPECT_NEAR(m[4] * p.y + m[5], 50, 1e-9);
}

TEST(MmposeCodec, SimccTakesTheArgmaxOverTheSplitRatioAndTheSmallerMaximum) {
  const TopDownCrop crop = mmpose_top_down_crop({0, 0, 48, 64}, 48, 64, 1.0);  // input pixel = image pixel
  std::vector<float> x(2 * 96, 0.0f), y(2 * 128, 0.0f);
  x[21] = 0.9f;         // keypoint 0 at x = 10.5
  y[40] = 0.6f;         // y = 20
  x[96 + 5] = -0.1f;    // keypoint 1: no positive response
  y[128 + 7] = -0.2f;
  for (auto& v : x) v = v == 0 ? -1.0f : v;
  for (auto& v : y) v = v == 0 ? -1.0f : v;
  const auto kp = decode_simcc(x, y, 2, 2.0, SimccScore::kMin, crop);
  EXPECT_DOUBLE_EQ(kp[0].x, 10.5);
  EXPECT_DOUBLE_EQ(kp[0].y, 20);
  EXPECT_FLOAT_EQ(float(kp[0].score), 0.6f);
  EXPECT_DOUBLE_EQ(kp[1].x, -0.5);  // (-1 / 2) in input pixels
  EXPECT_FLOAT_EQ(float(kp[1].score), -0.2f);
  EXPECT_FLOAT_EQ(float(decode_simcc(x, y, 2, 2.0, SimccScore::kMean, crop)[0].score), 0.75f);
}

TEST(MmposeCodec, HeatmapPeakMovesAQuarterTowardsTheLargerNeighbour) {
  const TopDownCrop crop = mmpose_top_down_crop({0, 0, 48, 64}, 48, 64, 1.0);
  std::vector<float> maps(12 * 16, 0.0f);
  maps[5 * 12 + 6] = 1.0f;
  maps[5 * 12 + 7] = 0.5f;  // right neighbour larger than the left
  maps[4 * 12 + 6] = 0.2f;  // upper neighbour larger than the lower
  const auto kp = decode_heatmaps(maps, 1, 16, 12, crop);
  EXPECT_DOUBLE_EQ(kp[0].x, 6.25 * 4);
  EXPECT_DOUBLE_EQ(kp[0].y, 4.75 * 4);
  EXPECT_FLOAT_EQ(float(kp[0].score), 1.0f);
}

}  // namespace
}  // namespace genzi::pose2d
