#include "genzi/body/lbs.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "tensor_compare.h"

namespace genzi::body {
namespace {
using genzi::test::max_abs;

TEST(Lbs, TheJointBlendEqualsRegressingTheShapedVertices) {
  at::manual_seed(3);
  const auto o = at::TensorOptions().dtype(at::kDouble);
  const at::Tensor regressor = at::rand({55, 200}, o);
  const at::Tensor v_template = at::randn({200, 3}, o);
  const at::Tensor shape_dirs = at::randn({200, 3, 12}, o);
  const at::Tensor coeffs = at::randn({2, 12}, o);
  const JointBlend blend = joint_blend(regressor, v_template, shape_dirs);
  const at::Tensor expected = vertices_to_joints(regressor, v_template + blend_shapes(coeffs, shape_dirs));
  EXPECT_LT(max_abs(blend_joints(blend, coeffs), expected), 1e-11);
  EXPECT_LT(max_abs(blend_joints(blend, coeffs.narrow(0, 0, 1)), expected.narrow(0, 0, 1)), 1e-11);
}

}  // namespace
}  // namespace genzi::body
