#include "genzi/body/kinematic_chain.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/autograd.h>

#include <vector>

#include "genzi/body/rotations.h"
#include "genzi/core/error.h"
#include "tensor_compare.h"

namespace genzi::body {
namespace {
using genzi::test::max_abs;

// SMPL-X's 55 parents.
const std::vector<int64_t> kSmplxParents = {-1, 0,  0,  0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  9,  9,  12, 13, 14, 16,
                                            17, 18, 19, 15, 15, 15, 20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20,
                                            37, 38, 21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53};

// Rigid transforms [R | t; 0 0 0 1] with random rotations and translations.
at::Tensor random_local(int64_t batch, int64_t joints, at::ScalarType dtype, uint64_t seed) {
  at::manual_seed(seed);
  const auto o = at::TensorOptions().dtype(dtype);
  const at::Tensor rotations = axis_angle_to_matrix(at::randn({batch * joints, 3}, o)).view({batch, joints, 3, 3});
  at::Tensor local = at::zeros({batch, joints, 4, 4}, o);
  local.narrow(2, 0, 3).narrow(3, 0, 3).copy_(rotations);
  local.narrow(2, 0, 3).select(3, 3).copy_(at::randn({batch, joints, 3}, o) * 0.2);
  local.select(2, 3).select(2, 3).fill_(1);
  return local;
}

struct Evaluated {
  at::Tensor world, grad;
};

Evaluated evaluate(const at::Tensor& local_values, const at::Tensor& upstream, ChainEvaluation evaluation) {
  const at::Tensor local = local_values.clone().requires_grad_(true);
  const at::Tensor world = compose_down_the_tree(local, kSmplxParents, evaluation);
  (world * upstream).sum().backward();
  return {world.detach(), local.grad()};
}

TEST(KinematicChain, TheCpuWalkMatchesTheBatchedLevelsValuesAndGradients) {
  for (const at::ScalarType dtype : {at::kDouble, at::kFloat}) {
    const double tolerance = dtype == at::kDouble ? 1e-12 : 2e-5;
    const at::Tensor local = random_local(3, 55, dtype, 7);
    const at::Tensor upstream = at::randn({3, 55, 4, 4}, local.options());
    const Evaluated walk = evaluate(local, upstream, ChainEvaluation::automatic);
    const Evaluated levels = evaluate(local, upstream, ChainEvaluation::tensor_ops);
    EXPECT_LT(max_abs(walk.world, levels.world), tolerance);
    EXPECT_LT(max_abs(walk.grad, levels.grad), tolerance * 10);
    // A leaf's world transform is the product of the transforms on its path to the root.
    std::vector<int64_t> path;  // root first
    for (int64_t j = 54; j != -1; j = kSmplxParents[std::size_t(j)]) path.insert(path.begin(), j);
    at::Tensor expected = local.select(1, path.front());
    for (std::size_t i = 1; i < path.size(); ++i) expected = at::matmul(expected, local.select(1, path[i]));
    EXPECT_LT(max_abs(walk.world.select(1, 54), expected), tolerance);
  }
}

TEST(KinematicChain, GradientsAgreeWithFiniteDifferences) {
  const std::vector<int64_t> parents = {-1, 0, 1, 1, 3};
  const at::Tensor local = random_local(1, 5, at::kDouble, 11);
  const at::Tensor upstream = at::randn({1, 5, 4, 4}, local.options());
  const at::Tensor input = local.clone().requires_grad_(true);
  (compose_down_the_tree(input, parents) * upstream).sum().backward();
  const at::Tensor analytic = input.grad();
  const double h = 1e-6;
  for (int64_t j = 0; j < 5; ++j)
    for (int64_t r = 0; r < 4; ++r)
      for (int64_t c = 0; c < 4; ++c) {
        at::Tensor plus = local.clone(), minus = local.clone();
        plus[0][j][r][c] += h;
        minus[0][j][r][c] -= h;
        const double numeric = ((compose_down_the_tree(plus, parents) * upstream).sum().item<double>() -
                                (compose_down_the_tree(minus, parents) * upstream).sum().item<double>()) /
                               (2 * h);
        EXPECT_NEAR(analytic[0][j][r][c].item<double>(), numeric, 1e-7) << j << " " << r << " " << c;
      }
}

TEST(KinematicChain, TakesStridedInputAndRefusesSecondDerivatives) {
  const at::Tensor local = random_local(2, 55, at::kDouble, 5);
  // The same transforms as a non-contiguous view (the batch reversed).
  const at::Tensor strided = local.flip(0).transpose(0, 1).contiguous().transpose(0, 1);
  ASSERT_FALSE(strided.is_contiguous());
  const at::Tensor upstream = at::randn({2, 55, 4, 4}, local.options());
  const Evaluated walk = evaluate(strided, upstream, ChainEvaluation::automatic);
  const Evaluated levels = evaluate(local.flip(0), upstream, ChainEvaluation::tensor_ops);
  EXPECT_LT(max_abs(walk.world, levels.world), 1e-12);
  EXPECT_LT(max_abs(walk.grad, levels.grad), 1e-11);

  const at::Tensor input = local.clone().requires_grad_(true);
  const at::Tensor total = compose_down_the_tree(input, kSmplxParents).sum();
  EXPECT_THROW(torch::autograd::grad({total}, {input}, {}, /*retain_graph=*/true, /*create_graph=*/true), Error);
}

TEST(KinematicChain, RejectsParentsAfterTheirChildrenAndBadShapes) {
  const at::Tensor local = random_local(1, 4, at::kDouble, 3);
  EXPECT_THROW(compose_down_the_tree(local, {-1, 0, 3, 1}), Error);
  EXPECT_THROW(compose_down_the_tree(local, {-1, 0, 1}), Error);
  EXPECT_THROW(compose_down_the_tree(local.narrow(2, 0, 3), {-1, 0, 1, 2}), Error);
}

}  // namespace
}  // namespace genzi::body
