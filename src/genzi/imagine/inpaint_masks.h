#pragma once
// The inpainting masks as images: the stage-1 silhouette dilation (spec §4.2) and the debug masks the reference
// writes per recorded step (spec §1.4).
#include <ATen/ATen.h>

#include <cstdint>

#include "genzi/core/image.h"

namespace genzi::imagine {

// OpenCV dilate with a size × size ones kernel, `iterations` times, default border; then > 0 → 255. A size or
// iteration count of 0 only binarises. `mask`: 1 channel.
Image8 dilate_silhouette(const Image8& mask, int size, int iterations);

// [H, W] float in [0, 1] from a 1-, 3- or 4-channel 8-bit mask (its first channel / 255).
at::Tensor mask_tensor(const Image8& mask);
// 1-channel 0/255 from a [H, W] mask (≥ 0.5 → 255).
Image8 mask_image(const at::Tensor& mask);

// What the reference saves as view{v}/mask_{i}.png: the latent-resolution mask the UNet saw at that step
// (nearest-downsampled by `scale`), upscaled back by nearest neighbour, as a 3-channel 0/255 image.
Image8 latent_mask_image(const at::Tensor& mask, std::int64_t scale);

// [1, 3, H, W] float in [0, 1] from an RGB or RGBA 8-bit image (alpha ignored), and back with the reference's
// ×255 truncation.
at::Tensor rgb_tensor(const Image8& image);
Image8 rgb_image(const at::Tensor& image);

}  // namespace genzi::imagine
