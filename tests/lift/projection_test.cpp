// CameraStack against geometry::Camera::project() / image size, in float64 and float32, its gradient against
// central differences, and its input checks.
#include "genzi/lift/projection.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <random>
#include <vector>

#include "genzi/core/error.h"
#include "gradient_check.h"

namespace genzi::lift {
namespace {

const auto f64 = torch::TensorOptions().dtype(torch::kDouble);

std::vector<geometry::Camera> random_cameras(int count, int size, std::mt19937& rng) {
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
  std::vector<geometry::Camera> cameras;
  for (int i = 0; i < count; ++i) {
    geometry::Camera c;
    c.eye = {coordinate(rng), coordinate(rng), coordinate(rng)};
    c.look_at = 0.2 * Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
    c.fov_deg = 40.0 + 10.0 * i;
    c.width = c.height = size;
    cameras.push_back(c);
  }
  return cameras;
}

at::Tensor random_points(int64_t count, std::mt19937& rng) {
  std::uniform_real_distribution<double> coordinate(-0.5, 0.5);
  at::Tensor points = torch::empty({count, 3}, f64);
  auto p = points.accessor<double, 2>();
  for (int64_t i = 0; i < count; ++i)
    for (int d = 0; d < 3; ++d) p[i][d] = coordinate(rng);
  return points;
}

TEST(CameraStack, MatchesCameraProjectDividedBySize) {
  std::mt19937 rng(3);
  for (const int size : {512, 300}) {
    const std::vector<geometry::Camera> cameras = random_cameras(4, size, rng);
    const CameraStack stack(cameras, f64);
    ASSERT_EQ(stack.size(), 4);
    EXPECT_EQ(stack.image_size(), size);
    const at::Tensor points = random_points(25, rng);
    const at::Tensor uv = stack.project(points);
    ASSERT_EQ(uv.sizes(), (at::IntArrayRef{4, 25, 2}));
    ASSERT_EQ(uv.scalar_type(), torch::kDouble);
    auto got = uv.accessor<double, 3>();
    auto p = points.accessor<double, 2>();
    for (int64_t k = 0; k < 4; ++k) {
      for (int64_t i = 0; i < 25; ++i) {
        const Eigen::Vector2d want = cameras[std::size_t(k)].project({p[i][0], p[i][1], p[i][2]}) / size;
        EXPECT_NEAR(got[k][i][0], want.x(), 1e-12 * (1 + std::abs(want.x())));
        EXPECT_NEAR(got[k][i][1], want.y(), 1e-12 * (1 + std::abs(want.y())));
      }
    }
  }
}

TEST(CameraStack, PointOnTheAxisProjectsToTheImageCentre) {
  geometry::Camera c;
  c.eye = {0, -2, 1};
  c.look_at = {0, 0, 1};
  const CameraStack stack({c}, f64);
  const at::Tensor uv = stack.project(torch::tensor({{0.0, 0.0, 1.0}, {0.0, 3.0, 1.0}}, f64));
  EXPECT_NEAR(uv[0][0][0].item<double>(), 0.5, 1e-15);
  EXPECT_NEAR(uv[0][0][1].item<double>(), 0.5, 1e-15);
  EXPECT_NEAR(uv[0][1][0].item<double>(), 0.5, 1e-15);
  EXPECT_NEAR(uv[0][1][1].item<double>(), 0.5, 1e-15);
  // A point above the axis is in the image's upper half (y down).
  const at::Tensor above = stack.project(torch::tensor({{0.0, 0.0, 1.5}}, f64));
  EXPECT_LT(above[0][0][1].item<double>(), 0.5);
  EXPECT_NEAR(above[0][0][0].item<double>(), 0.5, 1e-15);
}

TEST(CameraStack, Float32AgreesAndGradientIsFinite) {
  std::mt19937 rng(5);
  const std::vector<geometry::Camera> cameras = random_cameras(3, 512, rng);
  const CameraStack stack64(cameras, f64);
  const CameraStack stack32(cameras, torch::TensorOptions().dtype(torch::kFloat));
  const at::Tensor points = random_points(10, rng);
  const at::Tensor uv32 = stack32.project(points.to(torch::kFloat));
  EXPECT_EQ(uv32.scalar_type(), torch::kFloat);
  EXPECT_LT((uv32.to(torch::kDouble) - stack64.project(points)).abs().max().item<double>(), 1e-5);

  torch::manual_seed(5);
  const at::Tensor mix = torch::rand({3, 10, 2}, f64);  // random weights, so no gradient cancels by symmetry
  const auto f = [&](const at::Tensor& x) { return (stack64.project(x) * mix).sum(); };
  at::Tensor x = points.clone().requires_grad_(true);
  f(x).backward();
  EXPECT_TRUE(torch::isfinite(x.grad()).all().item<bool>());
  EXPECT_GT(x.grad().abs().max().item<double>(), 0.0);
  EXPECT_LT(test::gradient_error(f, points), 1e-7);
}

TEST(CameraStack, RejectsBadCamerasAndPoints) {
  geometry::Camera square;
  geometry::Camera wide = square;
  wide.width = 640;
  geometry::Camera smaller = square;
  smaller.width = smaller.height = 256;
  EXPECT_THROW(CameraStack({}, f64), Error);
  EXPECT_THROW(CameraStack({wide}, f64), Error);
  EXPECT_THROW(CameraStack({square, smaller}, f64), Error);
  const CameraStack stack({square}, f64);
  EXPECT_THROW(stack.project(torch::zeros({4, 2}, f64)), Error);
  EXPECT_THROW(stack.project(torch::zeros({3}, f64)), Error);
  EXPECT_THROW(stack.project(torch::zeros({4, 3}, torch::TensorOptions().dtype(torch::kFloat))), Error);
}

}  // namespace
}  // namespace genzi::lift
