#include "genzi/core/image.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "genzi/core/error.h"
#include "test_paths.h"

namespace genzi {
namespace {

Image8 gradient(int w, int h, int c) {
  Image8 image(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) image.at(x, y, k) = static_cast<std::uint8_t>((x * 37 + y * 11 + k * 80) % 256);
  return image;
}

TEST(Image, PngRoundTripsGrayRgbAndRgbaInRgbOrder) {
  const auto dir = test::scratch_dir("image-png");
  for (const int channels : {1, 3, 4}) {
    const Image8 image = gradient(7, 5, channels);
    const auto path = dir / (std::to_string(channels) + "-channels.png");
    write_image(path, image);
    const Image8 back = read_image(path);
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.channels, channels);
    EXPECT_EQ(back.data, image.data) << channels << " channels";
  }
  // On disk the file is a normal PNG: OpenCV itself sees red as its last (BGR) channel.
  Image8 red(2, 1, 3);
  red.at(0, 0, 0) = 255;
  red.at(1, 0, 2) = 200;  // second pixel blue
  write_image(dir / "red.PNG", red);
  const cv::Mat bgr = cv::imread((dir / "red.PNG").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(200, 0, 0));
}

TEST(Image, JpegIsCloseAndSixteenBitPngBecomesEightBit) {
  const auto dir = test::scratch_dir("image-jpeg");
  Image8 flat(16, 16, 3);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      flat.at(x, y, 0) = 200;
      flat.at(x, y, 1) = 100;
      flat.at(x, y, 2) = 30;
    }
  write_image(dir / "flat.jpg", flat);
  const Image8 back = read_image(dir / "flat.jpg");
  ASSERT_EQ(back.channels, 3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(back.at(8, 8, k), flat.at(8, 8, k), 4) << "channel " << k;

  cv::Mat deep(2, 2, CV_16UC3, cv::Scalar(257 * 10, 257 * 20, 65535));  // B, G, R
  ASSERT_TRUE(cv::imwrite((dir / "deep.png").string(), deep));
  const Image8 eight = read_image(dir / "deep.png");
  ASSERT_EQ(eight.channels, 3);
  EXPECT_EQ(eight.at(1, 1, 0), 255);  // R
  EXPECT_EQ(eight.at(1, 1, 1), 20);
  EXPECT_EQ(eight.at(1, 1, 2), 10);

  std::ifstream in(dir / "deep.png", std::ios::binary);
  const std::vector<std::uint8_t> encoded{std::istreambuf_iterator<char>(in), {}};
  EXPECT_EQ(decode_image(encoded.data(), encoded.size(), "embedded texture").data, eight.data);
}

TEST(Image, BadInputsNameTheFile) {
  const auto dir = test::scratch_dir("image-bad");
  const std::vector<std::uint8_t> junk(64, 'x');
  try {
    decode_image(junk.data(), junk.size(), "mesh.glb texture 0");
    ADD_FAILURE() << "decoded junk";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "mesh.glb texture 0");
  }
  EXPECT_THROW(decode_image(nullptr, 0, "empty"), Error);
  try {
    read_image(dir / "missing.png");
    ADD_FAILURE() << "read a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, (dir / "missing.png").string());
  }
  const Image8 ok = gradient(3, 3, 3);
  const auto expect_field = [&](const std::filesystem::path& path, const Image8& image, const char* field) {
    try {
      write_image(path, image);
      ADD_FAILURE() << "wrote " << path;
    } catch (const Error& e) {
      EXPECT_EQ(e.context().field, field) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(path));
  };
  expect_field(dir / "a.bmp", ok, "extension");
  expect_field(dir / "a.jpg", gradient(3, 3, 4), "channels");
  expect_field(dir / "a.png", gradient(3, 3, 2), "channels");
  Image8 short_buffer = ok;
  short_buffer.data.pop_back();
  expect_field(dir / "b.png", short_buffer, "data");
}

}  // namespace
}  // namespace genzi
