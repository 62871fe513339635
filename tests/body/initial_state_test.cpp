// The reference's fixed starting values: z0 from numpy's legacy Gaussian stream (spec §13.1) and the
// placement rotation R0 with its 6D form (spec §2.5, §6.2).
#include "genzi/body/initial_state.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "genzi/body/numpy_random.h"
#include "genzi/body/rotations.h"
#include "genzi/core/error.h"

namespace genzi::body {
namespace {

// spec §13.1, to 8 decimals.
constexpr std::array<double, 32> kSpecLatent = {
    1.62434536,  -0.61175641, -0.52817175, -1.07296862, 0.86540763,  -2.30153870, 1.74481176,  -0.76120690,
    0.31903910,  -0.24937038, 1.46210794,  -2.06014071, -0.32241720, -0.38405435, 1.13376944,  -1.09989127,
    -0.17242821, -0.87785842, 0.04221375,  0.58281521,  -1.10061918, 1.14472371,  0.90159072,  0.50249434,
    0.90085595,  -0.68372786, -0.12289023, -0.93576943, -0.26788808, 0.53035547,  -0.69166075, -0.39675353};

TEST(InitialState, LatentIsNumpyRandomStateOneRandn) {
  EXPECT_NEAR(NumpyLegacyRandom(1).random_sample(), 0.417022004702574, 1e-15);  // np.random.RandomState(1).rand()
  const std::vector<double> draws = NumpyLegacyRandom(kInitialLatentSeed).randn(32);
  ASSERT_EQ(draws.size(), 32u);
  for (std::size_t i = 0; i < 32; ++i) EXPECT_NEAR(draws[i], kSpecLatent[i], 1e-8) << i;

  const std::array<float, 32> z = initial_vposer_latent();
  for (std::size_t i = 0; i < 32; ++i) EXPECT_EQ(z[i], static_cast<float>(draws[i])) << i;
  const at::Tensor t32 = initial_vposer_latent_tensor(torch::kFloat);
  const at::Tensor t64 = initial_vposer_latent_tensor(torch::kDouble);
  ASSERT_EQ(t32.sizes(), (at::IntArrayRef{1, 32}));
  EXPECT_EQ(t64.scalar_type(), torch::kDouble);
  EXPECT_TRUE(torch::equal(t64, t32.to(torch::kDouble)));  // the float32 values, widened
  EXPECT_EQ(t32[0][31].item<float>(), z[31]);
}

TEST(InitialState, PlacementRotationsAndTheir6dForm) {
  const Eigen::Matrix3d sketchfab = placement_rotation(kPlacementAxes, kSketchfabPlacementAngles);
  const Eigen::Matrix3d proxs = placement_rotation(kPlacementAxes, kProxsPlacementAngles);
  Eigen::Matrix3d expected_sketchfab, expected_proxs;
  expected_sketchfab << 0, 0, -1, -1, 0, 0, 0, 1, 0;  // R_z(-90) R_x(90)
  expected_proxs << 0, 0, 1, 1, 0, 0, 0, 1, 0;        // R_z(90) R_x(90)
  EXPECT_LT((sketchfab - expected_sketchfab).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((proxs - expected_proxs).cwiseAbs().maxCoeff(), 1e-15);
  // SMPL-X up (+y) goes to world +z; its facing (+z) to -x (Sketchfab) or +x (PROX-S).
  EXPECT_LT((sketchfab * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((sketchfab * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((proxs * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-15);

  // Order matters: "zx" applies z first.
  const std::array<double, 2> angles = {30.0, 50.0};
  const Eigen::Matrix3d xz = placement_rotation("xz", angles);
  const Eigen::Matrix3d zx = placement_rotation("zx", std::array<double, 2>{50.0, 30.0});
  EXPECT_GT((xz - zx).cwiseAbs().maxCoeff(), 0.1);
  const double c = std::cos(30.0 * M_PI / 180), s = std::sin(30.0 * M_PI / 180);
  Eigen::Matrix3d rx;
  rx << 1, 0, 0, 0, c, -s, 0, s, c;  // the standard right-handed R_x
  EXPECT_LT((placement_rotation("x", std::array<double, 1>{30.0}) - rx).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(placement_rotation("xw", angles), Error);
  EXPECT_THROW(placement_rotation("xyz", angles), Error);

  const at::Tensor six = initial_global_orient_6d(kPlacementAxes, kSketchfabPlacementAngles, torch::kDouble);
  ASSERT_EQ(six.sizes(), (at::IntArrayRef{1, 6}));
  const at::Tensor expected6 = torch::tensor({0.0, 0.0, -1.0, 0.0, 0.0, 1.0}, torch::kDouble).view({1, 6});
  EXPECT_LT((six - expected6).abs().max().item<double>(), 1e-15);  // [R00, R01, R10, R11, R20, R21]
  const at::Tensor back = rotation_6d_to_matrix(six)[0];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(back[i][j].item<double>(), expected_sketchfab(i, j), 1e-15);
  }
  const at::Tensor prox6 = initial_global_orient_6d(kPlacementAxes, kProxsPlacementAngles, torch::kFloat);
  EXPECT_EQ(prox6.scalar_type(), torch::kFloat);
  EXPECT_LT((prox6 - torch::tensor({0.f, 0.f, 1.f, 0.f, 0.f, 1.f}).view({1, 6})).abs().max().item<float>(), 1e-7);
}

}  // namespace
}  // namespace genzi::body
