#include "genzi/nn/clip_image_processor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "genzi/core/error.h"
#include "genzi/nn/weights.h"

namespace genzi::nn {
namespace {

// PIL's fixed-point precision for 8-bit resampling (Resample.c: 32 - 8 - 2).
constexpr int kPrecisionBits = 22;

double bicubic_filter(double x) {
  constexpr double a = -0.5;
  x = std::abs(x);
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * a;
  return 0.0;
}

// Per output pixel: the first input pixel, how many follow, and their fixed-point weights.
struct ResampleCoefficients {
  int kernel_size = 0;
  std::vector<int> first;
  std::vector<int> count;
  std::vector<std::int32_t> weights;  // out_size × kernel_size
};

ResampleCoefficients resample_coefficients(int in_size, int out_size) {
  constexpr double support_unscaled = 2.0;
  const double scale = static_cast<double>(in_size) / out_size;
  const double filter_scale = std::max(scale, 1.0);
  const double support = support_unscaled * filter_scale;
  ResampleCoefficients c;
  c.kernel_size = static_cast<int>(std::ceil(support)) * 2 + 1;
  c.first.resize(out_size);
  c.count.resize(out_size);
  c.weights.assign(static_cast<std::size_t>(out_size) * c.kernel_size, 0);
  std::vector<double> w(c.kernel_size);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const int xmin = std::max(static_cast<int>(center - support + 0.5), 0);
    const int xmax = std::min(static_cast<int>(center + support + 0.5), in_size) - xmin;
    double total = 0.0;
    for (int x = 0; x < xmax; ++x) {
      w[x] = bicubic_filter((x + xmin - center + 0.5) / filter_scale);
      total += w[x];
    }
    for (int x = 0; x < xmax; ++x) {
      const double k = total != 0.0 ? w[x] / total : w[x];
      c.weights[static_cast<std::size_t>(xx) * c.kernel_size + x] =
          static_cast<std::int32_t>(k < 0 ? -0.5 + k * (1 << kPrecisionBits) : 0.5 + k * (1 << kPrecisionBits));
    }
    c.first[xx] = xmin;
    c.count[xx] = xmax;
  }
  return c;
}

std::uint8_t clip8(std::int64_t sum) {
  return static_cast<std::uint8_t>(std::clamp<std::int64_t>(sum >> kPrecisionBits, 0, 255));
}

Image8 resample_horizontal(const Image8& in, int width) {
  const ResampleCoefficients c = resample_coefficients(in.width, width);
  Image8 out(width, in.height, in.channels);
  for (int y = 0; y < in.height; ++y) {
    for (int xx = 0; xx < width; ++xx) {
      const std::int32_t* k = &c.weights[static_cast<std::size_t>(xx) * c.kernel_size];
      for (int ch = 0; ch < in.channels; ++ch) {
        std::int64_t sum = std::int64_t{1} << (kPrecisionBits - 1);
        for (int x = 0; x < c.count[xx]; ++x) sum += std::int64_t{in.at(c.first[xx] + x, y, ch)} * k[x];
        out.at(xx, y, ch) = clip8(sum);
      }
    }
  }
  return out;
}

Image8 resample_vertical(const Image8& in, int height) {
  const ResampleCoefficients c = resample_coefficients(in.height, height);
  Image8 out(in.width, height, in.channels);
  for (int yy = 0; yy < height; ++yy) {
    const std::int32_t* k = &c.weights[static_cast<std::size_t>(yy) * c.kernel_size];
    for (int x = 0; x < in.width; ++x) {
      for (int ch = 0; ch < in.channels; ++ch) {
        std::int64_t sum = std::int64_t{1} << (kPrecisionBits - 1);
        for (int y = 0; y < c.count[yy]; ++y) sum += std::int64_t{in.at(x, c.first[yy] + y, ch)} * k[y];
        out.at(x, yy, ch) = clip8(sum);
      }
    }
  }
  return out;
}

int size_field(const JsonConfig& json, const std::string& field, const std::string& key, int fallback) {
  if (!json.has(field)) return fallback;
  const nlohmann::json& value = json.json().at(field);
  if (value.is_number_integer()) return value.get<int>();
  require(value.is_object() && value.contains(key) && value.at(key).is_number_integer(), "unsupported image size",
          {.file = json.file().string(), .field = field, .value = value.dump(),
           .expected = "a number or an object with an integer \"" + key + "\""});
  return value.at(key).get<int>();
}

std::array<double, 3> channel_triple(const JsonConfig& json, const std::string& field, std::array<double, 3> fallback) {
  if (!json.has(field)) return fallback;
  const std::vector<double> values = json.require<std::vector<double>>(field);
  require(values.size() == 3, "expected one value per RGB channel",
          {.file = json.file().string(), .field = field, .value = std::to_string(values.size()) + " values",
           .expected = "3 values"});
  return {values[0], values[1], values[2]};
}

Image8 to_rgb(const Image8& image) {
  require(image.channels == 1 || image.channels == 3 || image.channels == 4, "unsupported image channel count",
          {.field = "image", .value = std::to_string(image.channels), .expected = "1, 3 or 4 channels"});
  if (image.channels == 3) return image;
  Image8 rgb(image.width, image.height, 3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int ch = 0; ch < 3; ++ch) rgb.at(x, y, ch) = image.at(x, y, image.channels == 1 ? 0 : ch);
    }
  }
  return rgb;
}

}  // namespace

ClipImageProcessorConfig clip_image_processor_config_from_json(const JsonConfig& json) {
  ClipImageProcessorConfig c;
  c.do_resize = json.get<bool>("do_resize", c.do_resize);
  c.shortest_edge = size_field(json, "size", "shortest_edge", c.shortest_edge);
  c.do_center_crop = json.get<bool>("do_center_crop", c.do_center_crop);
  c.crop_height = size_field(json, "crop_size", "height", c.crop_height);
  c.crop_width = size_field(json, "crop_size", "width", c.crop_width);
  c.do_rescale = json.get<bool>("do_rescale", c.do_rescale);
  c.rescale_factor = json.get<double>("rescale_factor", c.rescale_factor);
  c.do_normalize = json.get<bool>("do_normalize", c.do_normalize);
  c.image_mean = channel_triple(json, "image_mean", c.image_mean);
  c.image_std = channel_triple(json, "image_std", c.image_std);
  const int resample = json.get<int>("resample", 3);
  require(resample == 3, "unsupported resample filter",
          {.file = json.file().string(), .field = "resample", .value = std::to_string(resample), .expected = "3 (bicubic)"});
  for (const auto& [field, value] : {std::pair{"size", c.shortest_edge}, {"crop_size", std::min(c.crop_height, c.crop_width)}}) {
    require(value > 0, "image size must be positive",
            {.file = json.file().string(), .field = field, .value = std::to_string(value), .expected = "> 0"});
  }
  return c;
}

ClipImageProcessorConfig read_clip_image_processor_config(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "preprocessor_config.json";
  if (!std::filesystem::exists(file)) return {};
  return clip_image_processor_config_from_json(read_json_config(file));
}

Image8 resize_bicubic_like_pil(const Image8& image, int width, int height) {
  require(width > 0 && height > 0 && image.width > 0 && image.height > 0, "cannot resize an empty image",
          {.field = "image", .value = std::to_string(image.width) + "x" + std::to_string(image.height),
           .expected = "positive sizes"});
  Image8 out = image;
  if (width != image.width) out = resample_horizontal(out, width);
  if (height != image.height) out = resample_vertical(out, height);
  return out;
}

at::Tensor clip_pixel_values(const std::vector<Image8>& images, const ClipImageProcessorConfig& config) {
  require(!images.empty(), "no images to preprocess", {.field = "images", .expected = "at least one image"});
  std::vector<at::Tensor> batch;
  for (const Image8& original : images) {
    Image8 image = to_rgb(original);
    if (config.do_resize) {
      // transformers' get_resize_output_image_size: the long side becomes int(size · long / short).
      const int s = config.shortest_edge;
      const bool portrait = image.width <= image.height;
      const int short_side = portrait ? image.width : image.height, long_side = portrait ? image.height : image.width;
      const int new_long = static_cast<int>(static_cast<double>(s) * long_side / short_side);
      image = portrait ? resize_bicubic_like_pil(image, s, new_long) : resize_bicubic_like_pil(image, new_long, s);
    }
    int top = 0, left = 0, height = image.height, width = image.width;
    if (config.do_center_crop) {
      require(image.height >= config.crop_height && image.width >= config.crop_width,
              "image is smaller than the CLIP crop",
              {.field = "image", .value = std::to_string(image.width) + "x" + std::to_string(image.height),
               .expected = "at least " + std::to_string(config.crop_width) + "x" + std::to_string(config.crop_height)});
      top = (image.height - config.crop_height) / 2;
      left = (image.width - config.crop_width) / 2;
      height = config.crop_height;
      width = config.crop_width;
    }
    at::Tensor pixels = at::empty({3, height, width}, at::kFloat);
    float* out = pixels.data_ptr<float>();
    for (int ch = 0; ch < 3; ++ch) {
      const float mean = static_cast<float>(config.image_mean[ch]), std = static_cast<float>(config.image_std[ch]);
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          const double value = image.at(left + x, top + y, ch);
          // numpy: uint8 · python float is float64, then cast to float32; normalisation is in float32.
          float v = config.do_rescale ? static_cast<float>(value * config.rescale_factor) : static_cast<float>(value);
          if (config.do_normalize) v = (v - mean) / std;
          *out++ = v;
        }
      }
    }
    batch.push_back(pixels);
  }
  for (const at::Tensor& pixels : batch) {
    require(pixels.sizes() == batch.front().sizes(), "preprocessed images differ in size",
            {.field = "images", .value = shape_list_text(pixels.sizes().vec()),
             .expected = shape_list_text(batch.front().sizes().vec())});
  }
  return at::stack(batch);
}

}  // namespace genzi::nn
