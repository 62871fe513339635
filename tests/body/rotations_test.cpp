#include "tensor_compare.h"
#include "genzi/body/rotations.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/autograd.h>

#include <Eigen/Geometry>
#include <cmath>

#include "genzi/core/error.h"

namespace genzi::body {
namespace {
using genzi::test::max_abs;

at::Tensor mat3(std::initializer_list<double> values) {
  return torch::tensor(std::vector<double>(values), at::kDouble).view({3, 3});
}


// Rotation matrices without smplx's 1e-8 shift (which moves the angle by ~1e-8), for exact round trips.
at::Tensor exact_rotation(const at::Tensor& axis_angle) {
  const at::Tensor aa = axis_angle.to(at::kDouble).reshape({-1, 3}).contiguous();
  at::Tensor out = at::empty({aa.size(0), 3, 3}, at::kDouble);
  for (int64_t i = 0; i < aa.size(0); ++i) {
    const Eigen::Vector3d r(aa[i][0].item<double>(), aa[i][1].item<double>(), aa[i][2].item<double>());
    const Eigen::Matrix3d m = r.norm() > 0 ? Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) out[i][a][b] = m(a, b);
  }
  return out.to(axis_angle.scalar_type());
}

// Random axis-angle vectors with angles spread over [0, max_angle].
at::Tensor random_axis_angle(int64_t n, double max_angle, at::ScalarType dtype) {
  at::manual_seed(3);
  const at::Tensor axis = at::randn({n, 3}, at::kDouble);
  const at::Tensor angle = at::rand({n, 1}, at::kDouble) * max_angle;
  return (axis / axis.norm(2, {1}, true) * angle).to(dtype);
}

TEST(Rotations, AxisAngleToMatrixHandComputed) {
  const double h = M_PI / 2;
  const at::Tensor aa = torch::tensor({0.0, 0.0, h, M_PI, 0.0, 0.0, 0.0, 0.0, 0.0}, at::kDouble).view({3, 3});
  const at::Tensor r = axis_angle_to_matrix(aa);
  ASSERT_EQ(r.sizes(), (at::IntArrayRef{3, 3, 3}));
  EXPECT_LT(max_abs(r[0], mat3({0, -1, 0, 1, 0, 0, 0, 0, 1})), 1e-7);   // 90 deg about z: x -> y
  EXPECT_LT(max_abs(r[1], mat3({1, 0, 0, 0, -1, 0, 0, 0, -1})), 1e-7);  // 180 deg about x
  EXPECT_LT(max_abs(r[2], at::eye(3, at::kDouble)), 1e-15);            // zero: the identity

  // Against Eigen on an arbitrary axis.
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const double angle = 2.1;
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  const at::Tensor ours = axis_angle_to_matrix(
      torch::tensor({axis.x() * angle, axis.y() * angle, axis.z() * angle}, at::kDouble));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(ours[i][j].item<double>(), expected(i, j), 1e-8);
}

TEST(Rotations, MatrixToAxisAngleRoundTripsOverTheWholeRange) {
  // float64: exact to ~1e-10 up to just short of pi, where the trace formula would have lost 8 digits.
  const at::Tensor aa = random_axis_angle(2000, M_PI - 1e-6, at::kDouble);
  EXPECT_LT(max_abs(matrix_to_axis_angle(exact_rotation(aa)), aa), 1e-9);
  // Through smplx's Rodrigues the shift shows, and nothing more.
  EXPECT_LT(max_abs(matrix_to_axis_angle(axis_angle_to_matrix(aa)), aa), 5e-8);
  const at::Tensor near_pi = torch::tensor({0.0, M_PI - 1e-7, 0.0, 0.6 * (M_PI - 1e-5), 0.0, -0.8 * (M_PI - 1e-5)},
                                           at::kDouble).view({2, 3});
  EXPECT_LT(max_abs(matrix_to_axis_angle(exact_rotation(near_pi)), near_pi), 1e-8);
  // Tiny angles keep their magnitude (no 1e-8 floor) and the identity maps to zero.
  const at::Tensor tiny = torch::tensor({1e-9, -2e-9, 3e-10}, at::kDouble);
  EXPECT_LT(max_abs(matrix_to_axis_angle(axis_angle_to_matrix(tiny)), tiny), 1e-14);
  EXPECT_LT(matrix_to_axis_angle(at::eye(3, at::kDouble)).abs().max().item<double>(), 1e-15);

  // Exactly pi: the axis sign is arbitrary, but the rotation must be the same.
  const at::Tensor flip = mat3({-1, 0, 0, 0, 1, 0, 0, 0, -1});  // pi about y
  const at::Tensor back = matrix_to_axis_angle(flip);
  EXPECT_NEAR(back.norm().item<double>(), M_PI, 1e-12);
  EXPECT_LT(max_abs(exact_rotation(back), flip), 1e-12);

  // float32 keeps 1e-5 even at pi - 1e-3.
  const at::Tensor aa32 = random_axis_angle(2000, M_PI - 1e-3, at::kFloat);
  EXPECT_LT(max_abs(matrix_to_axis_angle(exact_rotation(aa32)), aa32), 2e-5);
  // Leading dimensions are kept.
  EXPECT_EQ(matrix_to_axis_angle(at::eye(3).expand({4, 5, 3, 3})).sizes(), (at::IntArrayRef{4, 5, 3}));
}

TEST(Rotations, GradientsAreFiniteAndCorrect) {
  // Through identity, generic and near-pi inputs: the unused Shepperd branches must not leak NaN.
  const at::Tensor aa =
      torch::tensor({0.0, 0.0, 0.0, 0.3, -0.2, 0.5, 0.0, 0.0, M_PI - 1e-4, 1e-9, 0.0, 0.0}, at::kDouble).view({4, 3});
  const at::Tensor r = axis_angle_to_matrix(aa).detach().requires_grad_(true);
  matrix_to_axis_angle(r).pow(2).sum().backward();
  EXPECT_TRUE(at::isfinite(r.grad()).all().item<bool>());

  const at::Tensor x = aa.clone().requires_grad_(true);
  axis_angle_to_matrix(x).sum().backward();
  EXPECT_TRUE(at::isfinite(x.grad()).all().item<bool>());

  // The round trip is the identity map away from pi, so its Jacobian is the identity.
  const at::Tensor generic = torch::tensor({0.4, -1.1, 0.7}, at::kDouble).requires_grad_(true);
  const at::Tensor jac = torch::autograd::grad({matrix_to_axis_angle(axis_angle_to_matrix(generic)).sum()}, {generic})[0];
  EXPECT_LT(max_abs(jac, torch::ones({3}, at::kDouble)), 1e-9);

  const at::Tensor six = torch::randn({5, 6}, at::kDouble).requires_grad_(true);
  rotation_6d_to_matrix(six).sum().backward();
  EXPECT_TRUE(at::isfinite(six.grad()).all().item<bool>());
}

TEST(Rotations, SixD) {
  // Row-major 3x2 block: columns a1 = (x0, x2, x4), a2 = (x1, x3, x5).
  const at::Tensor cases = torch::tensor({1.0, 0.0, 0.0, 1.0, 0.0, 0.0,    // identity
                                          2.0, 1.0, 0.0, 1.0, 0.0, 0.0,    // scaled, a2 not orthogonal
                                          0.0, 0.0, 1.0, 0.0, 0.0, 1.0},   // a1 = y, a2 = z
                                         at::kDouble).view({3, 6});
  const at::Tensor r = rotation_6d_to_matrix(cases);
  EXPECT_LT(max_abs(r[0], at::eye(3, at::kDouble)), 1e-15);
  EXPECT_LT(max_abs(r[1], at::eye(3, at::kDouble)), 1e-15);
  // b1 = y, b2 = z, b3 = y x z = x, as columns.
  EXPECT_LT(max_abs(r[2], mat3({0, 0, 1, 1, 0, 0, 0, 1, 0})), 1e-15);

  // b2 comes from the second column: perturbing a1's partner column only tilts b2, never b1.
  const at::Tensor skew = rotation_6d_to_matrix(torch::tensor({1.0, 0.5, 0.0, 1.0, 0.0, 0.3}, at::kDouble));
  EXPECT_LT(max_abs(skew.select(1, 0), torch::tensor({1.0, 0.0, 0.0}, at::kDouble)), 1e-15);

  // Any 6 numbers give a proper rotation; matrix -> 6D -> matrix is exact; 6D picks [R00 R01 R10 R11 R20 R21].
  at::manual_seed(5);
  const at::Tensor random = rotation_6d_to_matrix(at::randn({100, 6}, at::kDouble));
  EXPECT_LT(max_abs(at::matmul(random, random.transpose(1, 2)), at::eye(3, at::kDouble).expand({100, 3, 3})), 1e-12);
  EXPECT_LT(max_abs(at::linalg_det(random), at::ones({100}, at::kDouble)), 1e-12);
  EXPECT_LT(max_abs(rotation_6d_to_matrix(matrix_to_rotation_6d(random)), random), 1e-12);
  const at::Tensor m = mat3({1, 2, 3, 4, 5, 6, 7, 8, 9});
  EXPECT_EQ(max_abs(matrix_to_rotation_6d(m), torch::tensor({1.0, 2.0, 4.0, 5.0, 7.0, 8.0}, at::kDouble)), 0.0);
}

TEST(Rotations, RejectBadShapes) {
  EXPECT_THROW(axis_angle_to_matrix(at::zeros({4, 2})), Error);
  EXPECT_THROW(matrix_to_axis_angle(at::zeros({4, 3})), Error);
  EXPECT_THROW(rotation_6d_to_matrix(at::zeros({5})), Error);
  EXPECT_THROW(matrix_to_rotation_6d(at::zeros({3, 2})), Error);
  EXPECT_THROW(axis_angle_to_matrix(at::zeros({4, 3}, at::kLong)), Error);
}

}  // namespace
}  // namespace genzi::body
