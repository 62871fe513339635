#include "genzi/render/sampling.h"

#include <cmath>
#include <string>

#include "genzi/core/error.h"

namespace genzi::render {

SampleGrid::SampleGrid(int samples_per_pixel) : side_(int(std::lround(std::sqrt(double(std::max(samples_per_pixel, 0)))))) {
  require(samples_per_pixel >= 1 && side_ * side_ == samples_per_pixel, "samples per pixel must be a perfect square",
          {.field = "samples_per_pixel", .value = std::to_string(samples_per_pixel), .expected = "1, 4, 9, 16, ..."});
}

}  // namespace genzi::render
