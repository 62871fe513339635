#include "genzi/nn/clip_image_processor.h"

#include <gtest/gtest.h>

#include "clip_oracle_outputs.h"
#include "test_errors.h"

namespace genzi::nn {
namespace {

at::Tensor image_tensor(const Image8& image) {
  return at::from_blob(const_cast<std::uint8_t*>(image.data.data()), {image.height, image.width, image.channels},
                       at::kByte)
      .clone();
}

Image8 read_test_image(const std::string& name) {
  return read_image(test::clip_oracle_dir() / ("image_" + name + ".png"));
}

TEST(ClipImageProcessor, BicubicResizeIsPilsExactly) {
  const auto reference = test::clip_reference("preprocessing.safetensors");
  for (const std::string name : {"landscape", "portrait"}) {
    const Image8 image = read_test_image(name);
    for (const std::string tag : {"down", "up"}) {
      const at::Tensor& expected = reference.at(name + "_resize_" + tag);
      const Image8 resized =
          resize_bicubic_like_pil(image, static_cast<int>(expected.size(1)), static_cast<int>(expected.size(0)));
      EXPECT_EQ(test::max_abs_difference(image_tensor(resized), expected), 0.0) << name << " " << tag;
    }
  }
}

TEST(ClipImageProcessor, PixelValuesMatchClipImageProcessor) {
  const auto reference = test::clip_reference("preprocessing.safetensors");
  ClipImageProcessorConfig tiny;
  tiny.shortest_edge = tiny.crop_height = tiny.crop_width = 64;
  for (const std::string name : {"landscape", "portrait"}) {
    const Image8 image = read_test_image(name);
    EXPECT_LT(test::max_abs_difference(clip_pixel_values({image}, {})[0], reference.at(name + "_pixels_224")), 1e-6)
        << name;
    EXPECT_LT(test::max_abs_difference(clip_pixel_values({image}, tiny)[0], reference.at(name + "_pixels_64")), 1e-6)
        << name;
  }
}

TEST(ClipImageProcessor, ReadsThePreprocessorConfig) {
  const ClipImageProcessorConfig saved = read_clip_image_processor_config(test::clip_oracle_dir() / "clip");
  EXPECT_EQ(saved.shortest_edge, 64);
  EXPECT_EQ(saved.crop_height, 64);
  EXPECT_EQ(saved.crop_width, 64);
  // openai/clip-vit-base-patch32's file predates the size objects.
  const ClipImageProcessorConfig old = clip_image_processor_config_from_json(
      JsonConfig("preprocessor_config.json", {{"size", 224}, {"crop_size", 224}, {"resample", 3}}));
  EXPECT_EQ(old.shortest_edge, 224);
  EXPECT_EQ(old.crop_width, 224);
  test::expect_error(
      [] { clip_image_processor_config_from_json(JsonConfig("preprocessor_config.json", {{"resample", 2}})); },
      {"preprocessor_config.json", "resample", "bicubic"});
  test::expect_error(
      [] { clip_image_processor_config_from_json(JsonConfig("p.json", {{"image_mean", {0.5, 0.5}}})); },
      {"p.json", "image_mean", "3 values"});
}

TEST(ClipImageProcessor, ConvertsToRgbLikePil) {
  Image8 rgba(40, 30, 4, 0);
  Image8 rgb(40, 30, 3, 0);
  for (std::size_t i = 0; i < rgba.data.size(); ++i) rgba.data[i] = static_cast<std::uint8_t>(i * 7);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = rgba.at(x, y, c);
  ClipImageProcessorConfig config;
  config.shortest_edge = config.crop_height = config.crop_width = 24;
  EXPECT_TRUE(at::equal(clip_pixel_values({rgba}, config), clip_pixel_values({rgb}, config)));
  config.do_resize = false;
  test::expect_error([&] { clip_pixel_values({Image8(20, 30, 3)}, config); }, {"smaller than the CLIP crop", "20x30"});
  test::expect_error([&] { clip_pixel_values({Image8(30, 30, 2)}, config); }, {"channel", "2"});
}

}  // namespace
}  // namespace genzi::nn
