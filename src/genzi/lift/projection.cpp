#include "genzi/lift/projection.h"

#include <torch/types.h>

#include <string>

#include "genzi/core/error.h"

namespace genzi::lift {

CameraStack::CameraStack(const std::vector<geometry::Camera>& cameras, const at::TensorOptions& options) {
  require(!cameras.empty(), "a camera stack needs at least one camera", {.field = "cameras", .value = "0 cameras"});
  width_ = cameras.front().width;
  height_ = cameras.front().height;
  // x and y are both divided by one image size, as the reference divides both by 512 (its images are square).
  require(width_ == height_ && width_ > 0, "projection needs square images",
          {.field = "cameras[0]", .value = std::to_string(cameras.front().width) + "x" + std::to_string(cameras.front().height),
           .expected = "width == height > 0"});
  image_size_ = width_;
  const auto k = int64_t(cameras.size());
  at::Tensor matrices = torch::empty({k, 4, 4}, torch::TensorOptions().dtype(torch::kDouble));
  auto entries = matrices.accessor<double, 3>();
  for (int64_t i = 0; i < k; ++i) {
    const geometry::Camera& camera = cameras[std::size_t(i)];
    require(camera.width == cameras.front().width && camera.height == cameras.front().height,
            "every camera of a stack must have the same image size",
            {.field = "cameras[" + std::to_string(i) + "]",
             .value = std::to_string(camera.width) + "x" + std::to_string(camera.height),
             .expected = std::to_string(cameras.front().width) + "x" + std::to_string(cameras.front().height)});
    const Eigen::Matrix4d pv = camera.projection() * camera.world_to_camera();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) entries[i][r][c] = pv(r, c);
  }
  // Row 1 negated: image y points down, so v / H = (1 - ndc.y) / 2 = ((-ndc.y) + 1) / 2 like u / W.
  matrices.select(1, 1).neg_();
  // Stored transposed so that project() is one (N, 4) x (K, 4, 4) matmul.
  full_matrices_ = matrices.transpose(1, 2).contiguous().to(options);
}

at::Tensor CameraStack::project(const at::Tensor& points) const {
  require(points.dim() == 2 && points.size(1) == 3, "points to project must be (N, 3)",
          {.field = "points", .value = std::to_string(points.dim()) + "-d", .expected = "(N, 3)"});
  require(points.scalar_type() == full_matrices_.scalar_type() && points.device() == full_matrices_.device(),
          "points must have the camera stack's dtype and device", {.field = "points"});
  const at::Tensor homogeneous = torch::cat({points, torch::ones({points.size(0), 1}, points.options())}, 1);
  const at::Tensor clip = torch::matmul(homogeneous, full_matrices_);  // (K, N, 4): x, -y, z, w
  return (clip.slice(2, 0, 2) / clip.slice(2, 3, 4) + 1.0) * 0.5;
}

int64_t CameraStack::size() const { return full_matrices_.size(0); }

}  // namespace genzi::lift
