#pragma once
// The person box of an inpainted view: the bounding box of its inpainting mask's nonzero pixels. The person was
// painted into the mask, so the mask bounds them without a detector.
#include <array>
#include <optional>
#include <string>

#include "genzi/core/image.h"

namespace genzi::pose2d {

// [x_min, y_min, x_max + 1, y_max + 1] in pixels (the box's edges enclose every nonzero pixel; a single
// pixel at (x, y) gives [x, y, x + 1, y + 1]). A pixel counts when any channel is nonzero. std::nullopt for a
// mask with no nonzero pixel.
std::optional<std::array<double, 4>> mask_bounding_box(const Image8& mask);

// The same, but an empty mask throws genzi::Error naming `mask_file` (the field is "mask").
std::array<double, 4> person_box_from_mask(const Image8& mask, const std::string& mask_file);

// COCO (x, y, w, h) from [x0, y0, x1, y1].
inline std::array<double, 4> xyxy_to_xywh(const std::array<double, 4>& box) {
  return {box[0], box[1], box[2] - box[0], box[3] - box[1]};
}

}  // namespace genzi::pose2d
