#pragma once
// Differentiable projection of 3D points into the fit's cameras, exactly as the reference projects joints
// (spec §2.4, §6.2 step 5): clip = P V [X, 1], ndc = clip.xyz / clip.w, u = (ndc.x + 1) / 2 W,
// v = H - (ndc.y + 1) / 2 H, then divided by the image size (512) so that coordinates are in [0, 1]. This is
// geometry::Camera::project() with tensors; no half-pixel correction.
#include <ATen/core/Tensor.h>

#include <vector>

#include "genzi/geometry/camera.h"

namespace genzi::lift {

class CameraStack {
 public:
  // All cameras must share one square image size (the reference divides x and y of every view by the same 512);
  // throws genzi::Error otherwise or when `cameras` is empty. The matrices are built in float64, then cast.
  CameraStack(const std::vector<geometry::Camera>& cameras, const at::TensorOptions& options);
  // points (N, 3), of the options' dtype and device -> (K, N, 2) normalised pixel coordinates (x right, y down),
  // differentiable in points.
  at::Tensor project(const at::Tensor& points) const;
  int64_t size() const;
  double image_size() const { return image_size_; }

 private:
  at::Tensor full_matrices_;  // (K, 4, 4) (P V)^T with row 1 of P V negated, so that [X, 1] M gives (x, -y, z, w)
  double width_ = 0, height_ = 0, image_size_ = 0;
};

}  // namespace genzi::lift
