// The data and scene energies (spec §6.5 items 1, 2, 5, 6, 9, 10): values on hand-built cases (worked out by
// hand, or by an independent scalar loop), their edge cases, and autograd against central differences in float64.
#include "genzi/lift/energies.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <cmath>

#include "genzi/core/error.h"
#include "gradient_check.h"

namespace genzi::lift {
namespace {

const auto f64 = torch::TensorOptions().dtype(torch::kDouble);

TEST(ViewCountEnergy, BelowAtAndAboveTau) {
  const at::Tensor half = torch::full({4}, 0.5, f64);  // sum 2
  EXPECT_DOUBLE_EQ(view_count_energy(half, 3.0).item<double>(), 1.0);
  EXPECT_EQ(view_count_energy(torch::full({6}, 0.5, f64), 3.0).item<double>(), 0.0);  // sum == tau
  EXPECT_EQ(view_count_energy(torch::full({4}, 0.9, f64), 3.0).item<double>(), 0.0);  // sum 3.6 > tau

  const at::Tensor w = torch::tensor({0.2, 0.7, 0.4, 0.6}, f64);  // sum 1.9
  EXPECT_NEAR(view_count_energy(w, 3.0).item<double>(), 1.1, 1e-15);
  const auto f = [](const at::Tensor& x) { return view_count_energy(x, 3.0); };
  at::Tensor x = w.clone().requires_grad_(true);
  f(x).backward();
  EXPECT_TRUE(torch::allclose(x.grad(), torch::full({4}, -1.0, f64)));
  EXPECT_LT(test::gradient_error(f, w), 1e-8);
  // Above tau the term is flat.
  at::Tensor above = torch::full({4}, 0.9, f64).requires_grad_(true);
  view_count_energy(above, 3.0).backward();
  EXPECT_EQ(above.grad().abs().max().item<double>(), 0.0);
  EXPECT_THROW(view_count_energy(torch::ones({2, 2}, f64), 3.0), Error);
}

// sum_i (w_i / sum w) sum_j c_ij sum_d rho(r_ijd), one scalar at a time.
double joint2d_loop(const at::Tensor& projected, const at::Tensor& targets, const at::Tensor& confidences,
                    const at::Tensor& weights, double rho0) {
  auto x = projected.accessor<double, 3>();
  auto t = targets.accessor<double, 3>();
  auto c = confidences.accessor<double, 2>();
  auto w = weights.accessor<double, 1>();
  double weight_sum = 0.0, total = 0.0;
  for (int64_t i = 0; i < projected.size(0); ++i) weight_sum += w[i];
  for (int64_t i = 0; i < projected.size(0); ++i) {
    double view = 0.0;
    for (int64_t j = 0; j < projected.size(1); ++j) {
      for (int d = 0; d < 2; ++d) {
        const double r = x[i][j][d] - t[i][j][d];
        view += c[i][j] * rho0 * rho0 * r * r / (r * r + rho0 * rho0);
      }
    }
    total += w[i] / weight_sum * view;
  }
  return total;
}

TEST(Joint2dEnergy, HandValue) {
  // One view, one joint, residual (0.2, 0) with rho0 = 0.2: rho = 0.04 * 0.04 / 0.08 = 0.02; score 0.5 -> 0.01.
  const at::Tensor projected = torch::tensor({0.7, 0.3}, f64).view({1, 1, 2});
  const at::Tensor targets = torch::tensor({0.5, 0.3}, f64).view({1, 1, 2});
  const at::Tensor scores = torch::full({1, 1}, 0.5, f64);
  EXPECT_NEAR(joint2d_energy(projected, targets, scores, torch::full({1}, 0.3, f64), 0.2).item<double>(), 0.01, 1e-15);
}

TEST(Joint2dEnergy, MatchesScalarLoopIsScaleFreeInWeightsAndHasTheRightGradient) {
  torch::manual_seed(11);
  const at::Tensor projected = torch::rand({3, 6, 2}, f64);
  const at::Tensor targets = torch::rand({3, 6, 2}, f64);
  const at::Tensor scores = torch::rand({3, 6}, f64);
  const at::Tensor weights = torch::sigmoid(torch::randn({3}, f64));
  const double rho0 = 0.2;
  const double value = joint2d_energy(projected, targets, scores, weights, rho0).item<double>();
  EXPECT_NEAR(value, joint2d_loop(projected, targets, scores, weights, rho0), 1e-14);
  // The view weights enter only through w / sum w.
  EXPECT_NEAR(joint2d_energy(projected, targets, scores, 3.0 * weights, rho0).item<double>(), value, 1e-14);

  EXPECT_LT(test::gradient_error([&](const at::Tensor& x) { return joint2d_energy(x, targets, scores, weights, rho0); },
                                 projected),
            1e-8);
  EXPECT_LT(test::gradient_error([&](const at::Tensor& x) { return joint2d_energy(projected, x, scores, weights, rho0); },
                                 targets),
            1e-8);
  EXPECT_LT(test::gradient_error([&](const at::Tensor& x) { return joint2d_energy(projected, targets, x, weights, rho0); },
                                 scores),
            1e-8);
  EXPECT_LT(test::gradient_error([&](const at::Tensor& x) { return joint2d_energy(projected, targets, scores, x, rho0); },
                                 weights),
            1e-8);
}

TEST(Joint2dEnergy, RejectsMismatchedShapes) {
  const at::Tensor joints = torch::zeros({2, 6, 2}, f64);
  const at::Tensor scores = torch::ones({2, 6}, f64);
  const at::Tensor weights = torch::ones({2}, f64);
  EXPECT_THROW(joint2d_energy(joints, torch::zeros({2, 5, 2}, f64), scores, weights, 0.2), Error);
  EXPECT_THROW(joint2d_energy(joints, joints, torch::ones({2, 5}, f64), weights, 0.2), Error);
  EXPECT_THROW(joint2d_energy(joints, joints, scores, torch::ones({3}, f64), 0.2), Error);
  EXPECT_THROW(joint2d_energy(joints, joints, scores, weights, 0.0), Error);  // rho0 must be > 0
}

TEST(SceneEnergies, SomeVerticesPenetrate) {
  // theta = -0.01: psi = -0.05 and -0.2 are below it, at depths 0.04 and 0.19; mean 0.115.
  const at::Tensor psi = torch::tensor({0.3, -0.05, 0.02, -0.2, -0.01}, f64);
  const SceneEnergies e = scene_energies(psi, -0.01);
  EXPECT_EQ(e.penetrating, 2);
  EXPECT_NEAR(e.intersect.item<double>(), 0.115, 1e-15);
  EXPECT_EQ(e.nocontact.item<double>(), 0.0);

  const auto intersect = [](const at::Tensor& x) { return scene_energies(x, -0.01).intersect; };
  at::Tensor x = psi.clone().requires_grad_(true);
  intersect(x).backward();
  EXPECT_TRUE(torch::allclose(x.grad(), torch::tensor({0.0, -0.5, 0.0, -0.5, 0.0}, f64)));
  // The vertex exactly at theta is not in the set; central differences there would straddle the kink.
  const at::Tensor away = psi.slice(0, 0, 4);
  EXPECT_LT(test::gradient_error(intersect, away), 1e-8);
}

TEST(SceneEnergies, NothingPenetrates) {
  // The closest vertex is 0.02 above the surface: 0.03 above theta = -0.01.
  const at::Tensor psi = torch::tensor({0.3, 0.05, 0.02, 0.2}, f64);
  const SceneEnergies e = scene_energies(psi, -0.01);
  EXPECT_EQ(e.penetrating, 0);
  EXPECT_EQ(e.intersect.item<double>(), 0.0);
  EXPECT_NEAR(e.nocontact.item<double>(), 0.03, 1e-15);

  const auto nocontact = [](const at::Tensor& x) { return scene_energies(x, -0.01).nocontact; };
  at::Tensor x = psi.clone().requires_grad_(true);
  nocontact(x).backward();
  EXPECT_TRUE(torch::equal(x.grad(), torch::tensor({0.0, 0.0, 1.0, 0.0}, f64)));
  EXPECT_LT(test::gradient_error(nocontact, psi), 1e-8);

  // PROX's theta = 0 with a vertex exactly on the surface: nothing penetrates and the contact term is 0.
  const SceneEnergies touching = scene_energies(torch::tensor({0.0, 0.1}, f64), 0.0);
  EXPECT_EQ(touching.penetrating, 0);
  EXPECT_EQ(touching.nocontact.item<double>(), 0.0);
  EXPECT_THROW(scene_energies(torch::zeros({0}, f64), 0.0), Error);
}

TEST(FloatingEnergy, HandValueAndGradient) {
  // t_z - p_z = 0.1: sigmoid(1).
  const double sigmoid1 = 1.0 / (1.0 + std::exp(-1.0));
  EXPECT_NEAR(floating_energy(torch::tensor({0.1, 0.2, 0.5}, f64), 0.4).item<double>(), sigmoid1, 1e-15);
  // Batched: the mean of sigmoid(1) and sigmoid(-2).
  const at::Tensor batch = torch::tensor({{0.1, 0.2, 0.5}, {3.0, -1.0, 0.2}}, f64);
  const double sigmoid_minus2 = 1.0 / (1.0 + std::exp(2.0));
  EXPECT_NEAR(floating_energy(batch, 0.4).item<double>(), 0.5 * (sigmoid1 + sigmoid_minus2), 1e-15);
  EXPECT_LT(test::gradient_error([](const at::Tensor& x) { return floating_energy(x, 0.4); }, batch), 1e-8);
  EXPECT_THROW(floating_energy(torch::zeros({2}, f64), 0.0), Error);
}

TEST(Joint3dEnergy, HandValueAndGradient) {
  // rho0 = 1: rho(1) = 1 / 2, rho(2) = 4 / 5; per joint sums 0.5 and 0.8; mean 0.65.
  const at::Tensor joints = torch::tensor({{1.0, 0.0, 0.0}, {0.0, 2.0, 0.0}}, f64);
  EXPECT_NEAR(joint3d_energy(joints, torch::zeros({2, 3}, f64), 1.0).item<double>(), 0.65, 1e-15);
  torch::manual_seed(13);
  const at::Tensor init = torch::randn({5, 3}, f64);
  const at::Tensor moved = init + 0.7 * torch::randn({5, 3}, f64);
  EXPECT_LT(test::gradient_error([&](const at::Tensor& x) { return joint3d_energy(x, init, 1.0); }, moved), 1e-8);
  EXPECT_THROW(joint3d_energy(joints, torch::zeros({3, 3}, f64), 1.0), Error);
}

}  // namespace
}  // namespace genzi::lift
