#include "genzi/imagine/inpaint_masks.h"

#include <torch/types.h>

#include <opencv2/imgproc.hpp>

#include "genzi/core/error.h"
#include "genzi/imagine/dynamic_mask.h"

namespace genzi::imagine {

namespace {

void require_channels(const Image8& image, std::initializer_list<int> allowed, const char* field) {
  bool ok = !image.empty();
  if (ok) ok = std::find(allowed.begin(), allowed.end(), image.channels) != allowed.end();
  require(ok, "unexpected image layout",
          {.field = field, .value = std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                                    std::to_string(image.channels),
           .expected = field == std::string("mask") ? "a 1-, 3- or 4-channel mask" : "an RGB or RGBA image"});
}

}  // namespace

Image8 dilate_silhouette(const Image8& mask, int size, int iterations) {
  require_channels(mask, {1}, "mask");
  Image8 out = mask;
  cv::Mat m(out.height, out.width, CV_8UC1, out.data.data());
  if (size > 0 && iterations > 0) {
    cv::dilate(m, m, cv::Mat::ones(size, size, CV_8U), cv::Point(-1, -1), iterations);
  }
  cv::threshold(m, m, 0, 255, cv::THRESH_BINARY);
  return out;
}

at::Tensor mask_tensor(const Image8& mask) {
  require_channels(mask, {1, 3, 4}, "mask");
  const at::Tensor bytes = torch::from_blob(const_cast<std::uint8_t*>(mask.data.data()),
                                            {mask.height, mask.width, mask.channels}, torch::kUInt8);
  return bytes.select(2, 0).to(torch::kFloat) / 255.0;
}

Image8 mask_image(const at::Tensor& mask) {
  const at::Tensor bytes = (mask.to(torch::kFloat).cpu() >= 0.5).to(torch::kUInt8).mul(255).contiguous();
  Image8 out(int(bytes.size(1)), int(bytes.size(0)), 1);
  std::memcpy(out.data.data(), bytes.data_ptr<std::uint8_t>(), out.data.size());
  return out;
}

Image8 latent_mask_image(const at::Tensor& mask, std::int64_t scale) {
  const std::int64_t height = mask.size(0), width = mask.size(1);
  const at::Tensor small = latent_mask(mask.to(torch::kFloat).cpu(), height / scale, width / scale);
  const at::Tensor up = small.repeat_interleave(scale, 2).repeat_interleave(scale, 3)[0][0];
  const at::Tensor bytes = (up >= 0.5).to(torch::kUInt8).mul(255).unsqueeze(2).expand({-1, -1, 3}).contiguous();
  Image8 out(int(bytes.size(1)), int(bytes.size(0)), 3);
  std::memcpy(out.data.data(), bytes.data_ptr<std::uint8_t>(), out.data.size());
  return out;
}

at::Tensor rgb_tensor(const Image8& image) {
  require_channels(image, {3, 4}, "image");
  const at::Tensor bytes = torch::from_blob(const_cast<std::uint8_t*>(image.data.data()),
                                            {image.height, image.width, image.channels}, torch::kUInt8);
  return bytes.slice(2, 0, 3).permute({2, 0, 1}).unsqueeze(0).to(torch::kFloat) / 255.0;
}

Image8 rgb_image(const at::Tensor& image) {
  // The reference's (x * 255).astype(uint8) on values in [0, 1]: truncation, not rounding.
  const at::Tensor bytes = (image[0].to(torch::kFloat).cpu().clamp(0, 1) * 255.0).to(torch::kUInt8).permute({1, 2, 0}).contiguous();
  Image8 out(int(bytes.size(1)), int(bytes.size(0)), 3);
  std::memcpy(out.data.data(), bytes.data_ptr<std::uint8_t>(), out.data.size());
  return out;
}

}  // namespace genzi::imagine
