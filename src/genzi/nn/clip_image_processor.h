#pragma once
// transformers 4.31 CLIPImageProcessor on a genzi image: resize the shortest side (bicubic, as PIL's
// Image.resize(BICUBIC) computes it on 8-bit images, reproduced bit for bit: separable, antialiased when
// shrinking, 22-bit fixed-point weights, the horizontal pass first and rounded to uint8 in between), centre crop
// with top = (h - crop) // 2, rescale by 1/255 and normalise with CLIP's mean and std.
#include <ATen/ATen.h>

#include <array>
#include <filesystem>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/nn/json_config.h"

namespace genzi::nn {

struct ClipImageProcessorConfig {
  bool do_resize = true;
  int shortest_edge = 224;
  bool do_center_crop = true;
  int crop_height = 224;
  int crop_width = 224;
  bool do_rescale = true;
  double rescale_factor = 1.0 / 255.0;
  bool do_normalize = true;
  std::array<double, 3> image_mean{0.48145466, 0.4578275, 0.40821073};
  std::array<double, 3> image_std{0.26862954, 0.26130258, 0.27577711};
};

// A preprocessor_config.json: `size` as {"shortest_edge": n} or a bare number (older CLIPFeatureExtractor
// files), `crop_size` as {"height", "width"} or a number; only resample 3 (bicubic) is implemented.
ClipImageProcessorConfig clip_image_processor_config_from_json(const JsonConfig& json);
// dir/preprocessor_config.json when the folder has one, else the CLIPImageProcessor defaults above.
ClipImageProcessorConfig read_clip_image_processor_config(const std::filesystem::path& dir);

// PIL's Image.resize((width, height), Image.BICUBIC) for an 8-bit image of any channel count.
Image8 resize_bicubic_like_pil(const Image8& image, int width, int height);

// The processor's pixel_values for `images` (RGB; RGBA loses its alpha and grey is replicated, as PIL's
// convert("RGB") does): [B, 3, H, W] float32 on the CPU. All images must come out the same size.
at::Tensor clip_pixel_values(const std::vector<Image8>& images, const ClipImageProcessorConfig& config);

}  // namespace genzi::nn
