#include "genzi/pose2d/person_box.h"

#include <algorithm>

#include "genzi/core/error.h"

namespace genzi::pose2d {

std::optional<std::array<double, 4>> mask_bounding_box(const Image8& mask) {
  int x0 = mask.width, y0 = mask.height, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      bool set = false;
      for (int c = 0; c < mask.channels; ++c) set = set || mask.at(x, y, c) != 0;
      if (!set) continue;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return std::nullopt;
  return std::array<double, 4>{double(x0), double(y0), double(x1 + 1), double(y1 + 1)};
}

std::array<double, 4> person_box_from_mask(const Image8& mask, const std::string& mask_file) {
  const auto box = mask_bounding_box(mask);
  if (!box) {
    throw Error("the inpainting mask is empty, so there is no person box",
                {.file = mask_file, .field = "mask", .value = "no nonzero pixel",
                 .expected = "a mask covering the person"});
  }
  return *box;
}

}  // namespace genzi::pose2d
