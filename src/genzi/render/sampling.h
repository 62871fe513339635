#pragma once
// Where a pixel's samples lie: a k x k stratified grid at the centres of its cells, the same for every pixel
// and every run (deterministic anti-aliasing; 1 sample is the pixel centre, as a rasteriser samples).
#include <Eigen/Core>

namespace genzi::render {

class SampleGrid {
 public:
  explicit SampleGrid(int samples_per_pixel);  // a perfect square; throws genzi::Error otherwise
  int size() const { return side_ * side_; }
  // Offset of sample s inside its pixel, in [0, 1)^2 (pixel (i, j) spans [i, i+1) x [j, j+1)).
  Eigen::Vector2d offset(int s) const { return {(s % side_ + 0.5) / side_, (s / side_ + 0.5) / side_}; }

 private:
  int side_;
};

}  // namespace genzi::render
