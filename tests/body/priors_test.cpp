// Priors and the Geman-McClure penalty: hand-computed values, the reference's angle-prior table, batching,
// and autograd gradients against central differences in float64.
#include "genzi/body/priors.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <functional>

#include "genzi/body/robust.h"
#include "genzi/core/error.h"

namespace genzi::body {
namespace {

const auto f64 = torch::TensorOptions().dtype(torch::kDouble);

// Max |autograd - central difference| of sum(f(x)) over every coordinate of x.
double gradient_error(const std::function<at::Tensor(const at::Tensor&)>& f, const at::Tensor& x0) {
  at::Tensor x = x0.clone().requires_grad_(true);
  f(x).sum().backward();
  const at::Tensor analytic = x.grad();
  const double h = 1e-6;
  at::Tensor flat = x0.clone().reshape({-1});
  double worst = 0.0;
  for (int64_t i = 0; i < flat.numel(); ++i) {
    at::Tensor plus = flat.clone(), minus = flat.clone();
    plus[i] += h;
    minus[i] -= h;
    const double numeric = (f(plus.view(x0.sizes())).sum().item<double>() - f(minus.view(x0.sizes())).sum().item<double>()) / (2 * h);
    worst = std::max(worst, std::abs(numeric - analytic.reshape({-1})[i].item<double>()));
  }
  return worst;
}

// Random values with |v| >= 0.05, away from the kinks of relu and |.| at zero.
at::Tensor away_from_zero(std::vector<int64_t> shape) {
  torch::manual_seed(7);
  const at::Tensor magnitude = 0.05 + torch::rand(shape, f64);
  return torch::where(torch::rand(shape, f64) < 0.5, -magnitude, magnitude);
}

TEST(Priors, AnglePriorTableIsTheReferences) {
  using Rule = AnglePriorEntry::Rule;
  int positive = 0, negative = 0, magnitude = 0;
  for (const auto& e : kAnglePriorEntries) {
    EXPECT_GE(e.joint, 1);
    EXPECT_LE(e.joint, 21);
    EXPECT_GE(e.axis, 0);
    EXPECT_LE(e.axis, 2);
    positive += e.rule == Rule::positive;
    negative += e.rule == Rule::negative;
    magnitude += e.rule == Rule::magnitude;
  }
  EXPECT_EQ(positive, 5);  // hips x, left collar / shoulder / elbow y
  EXPECT_EQ(negative, 11);
  EXPECT_EQ(magnitude, 11);
}

TEST(Priors, AnglePriorValuesBatchingAndGradient) {
  // Body-pose row = SMPL-X joint - 1.
  at::Tensor pose = torch::zeros({21, 3}, f64);
  pose[0][0] = 0.3;    // left_hip x, relu(+): 0.3
  pose[1][0] = -0.2;   // right_hip x, relu(+): 0
  pose[2][0] = -0.4;   // spine1 x, relu(-): 0.4
  pose[12][1] = 0.1;   // left_collar y, relu(+): 0.1
  pose[13][1] = 0.1;   // right_collar y, relu(-): 0
  pose[14][2] = -0.5;  // head z, |.|: 0.5
  pose[19][1] = 0.25;  // left_wrist y, |.|: 0.25
  pose[19][0] = 1.0;   // left_wrist x: not in the prior
  pose[3][2] = 2.0;    // left_knee z: not in the prior
  const at::Tensor batch = torch::stack({pose, -pose});  // (2, 21, 3)
  const at::Tensor value = angle_prior(batch);
  ASSERT_EQ(value.sizes(), (at::IntArrayRef{2}));
  EXPECT_NEAR(value[0].item<double>(), 1.55 / 27, 1e-15);
  // Negated: right_hip 0.2, right_collar 0.1, head 0.5, left_wrist 0.25.
  EXPECT_NEAR(value[1].item<double>(), 1.05 / 27, 1e-15);
  EXPECT_TRUE(torch::equal(angle_prior(batch.reshape({2, 63})), value));
  EXPECT_EQ(angle_prior(pose).dim(), 0);  // one pose, one scalar

  EXPECT_LT(gradient_error([](const at::Tensor& x) { return angle_prior(x); }, away_from_zero({3, 21, 3})), 1e-8);
  EXPECT_THROW(angle_prior(torch::zeros({2, 22, 3}, f64)), Error);
  EXPECT_THROW(angle_prior(torch::zeros({2, 62}, f64)), Error);
}

TEST(Priors, LatentPosePriorAndBetasValuesAndGradients) {
  const at::Tensor z = torch::arange(1, 33, f64).div(10);  // mean of (k/10)^2 over k = 1..32
  EXPECT_NEAR(vposer_latent_prior(z).item<double>(), 11440.0 / 100 / 32, 1e-12);
  EXPECT_EQ(vposer_latent_prior(torch::zeros({4, 32}, f64)).sizes(), (at::IntArrayRef{4}));
  EXPECT_THROW(vposer_latent_prior(torch::zeros({4, 31}, f64)), Error);

  EXPECT_NEAR(axis_angle_pose_prior(torch::full({21, 3}, 0.5, f64)).item<double>(), 0.25, 1e-15);
  at::Tensor pose = torch::zeros({63}, f64);
  pose[5] = 3.0;
  EXPECT_NEAR(axis_angle_pose_prior(pose).item<double>(), 9.0 / 63, 1e-15);
  EXPECT_TRUE(torch::allclose(axis_angle_pose_prior(pose.view({1, 21, 3})), axis_angle_pose_prior(pose.view({1, 63}))));

  at::Tensor betas = torch::zeros({10}, f64);
  betas[0] = 2.0;
  betas[1] = 1.0;
  betas[9] = 3.0;
  EXPECT_NEAR(betas_prior(betas).item<double>(), (0.25 * 4 + 1 + 9) / 10, 1e-15);
  EXPECT_NEAR(betas_prior(betas, 1.0).item<double>(), (4.0 + 1 + 9) / 10, 1e-15);
  EXPECT_EQ(betas_prior(torch::zeros({3, 10}, f64)).sizes(), (at::IntArrayRef{3}));

  const at::Tensor x = away_from_zero({2, 63});
  EXPECT_LT(gradient_error([](const at::Tensor& v) { return vposer_latent_prior(v); }, x.narrow(1, 0, 32)), 1e-8);
  EXPECT_LT(gradient_error([](const at::Tensor& v) { return axis_angle_pose_prior(v); }, x), 1e-8);
  EXPECT_LT(gradient_error([](const at::Tensor& v) { return betas_prior(v); }, x.narrow(1, 0, 10)), 1e-8);
}

TEST(Priors, GemanMcClureValuesAndGradient) {
  const at::Tensor r = torch::tensor({0.0, 0.2, -0.2, 0.1, 100.0}, f64);
  const at::Tensor rho = geman_mcclure(r, 0.2);
  EXPECT_EQ(rho[0].item<double>(), 0.0);
  EXPECT_NEAR(rho[1].item<double>(), 0.02, 1e-15);  // r = rho0: rho0^2 / 2
  EXPECT_NEAR(rho[2].item<double>(), 0.02, 1e-15);
  EXPECT_NEAR(rho[3].item<double>(), 0.04 * 0.01 / 0.05, 1e-15);
  EXPECT_NEAR(rho[4].item<double>(), 0.04 * 1e4 / (1e4 + 0.04), 1e-15);  // saturates at rho0^2
  EXPECT_EQ(geman_mcclure(torch::zeros({2, 17, 2}, f64), 1.0).sizes(), (at::IntArrayRef{2, 17, 2}));
  EXPECT_LT(gradient_error([](const at::Tensor& v) { return geman_mcclure(v, 0.2); }, away_from_zero({4, 2})), 1e-8);
  EXPECT_THROW(geman_mcclure(r, 0.0), Error);
}

}  // namespace
}  // namespace genzi::body
