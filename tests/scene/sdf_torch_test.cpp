#include "genzi/scene/sdf_torch.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/autograd.h>
#include <torch/cuda.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/scene/sdf.h"

namespace genzi::scene {
namespace {

SdfGrid random_grid(unsigned seed) {
  SdfGrid grid;
  grid.min = {-0.7, 0.2, -1.1};
  grid.max = {0.9, 1.4, 0.3};
  grid.dim_x = 7;
  grid.dim_y = 5;
  grid.dim_z = 6;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(-1.f, 1.f);
  grid.values.resize(grid.num_voxels());
  for (float& v : grid.values) v = value(rng);
  return grid;
}

// Each way sample() computes: the CPU sampler, and the tensor ops of the other devices (on the CPU too).
struct SamplerSetup {
  c10::Device device;
  SdfSampling sampling;
  std::string name() const {
    return device.str() + (sampling == SdfSampling::tensor_ops ? " tensor ops" : " automatic");
  }
};

std::vector<SamplerSetup> setups() {
  std::vector<SamplerSetup> out{{c10::Device(c10::kCPU), SdfSampling::automatic}, {c10::Device(c10::kCPU), SdfSampling::tensor_ops}};
  if (torch::cuda::is_available()) out.push_back({c10::Device(c10::kCUDA, 0), SdfSampling::automatic});
  return out;
}

// Points inside the box, just outside it on one or more axes, and far outside.
torch::Tensor test_points(const SdfGrid& grid, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-0.25, 1.25);
  torch::Tensor points = torch::empty({n, 3}, torch::kFloat);
  auto a = points.accessor<float, 2>();
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) a[i][c] = static_cast<float>(grid.min[c] + unit(rng) * (grid.max[c] - grid.min[c]));
  }
  return points;
}

TEST(SdfTorch, ValuesAndGradientsMatchTheCpuSamplerOnEveryDevice) {
  const SdfGrid grid = random_grid(5);
  const torch::Tensor cpu_points = test_points(grid, 400, 6);
  for (const SamplerSetup& setup : setups()) {
    SCOPED_TRACE(setup.name());
    const c10::Device device = setup.device;
    const SdfTensor sdf(grid, device, setup.sampling);
    const torch::Tensor points = cpu_points.to(device).clone().requires_grad_(true);  // a fresh leaf per setup
    const torch::Tensor values = sdf.sample(points);
    ASSERT_EQ(values.sizes(), torch::IntArrayRef({400}));
    values.sum().backward();
    const torch::Tensor got = values.detach().cpu();
    const torch::Tensor grad = points.grad().cpu();
    int clamped_axes = 0;
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3f p(cpu_points[i][0].item<float>(), cpu_points[i][1].item<float>(),
                              cpu_points[i][2].item<float>());
      const SdfSample expected = sample_with_gradient(grid, p);
      EXPECT_NEAR(got[i].item<float>(), expected.value, 1e-6f) << i;
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(grad[i][c].item<float>(), expected.gradient[c], 1e-4f * std::max(1.f, std::abs(expected.gradient[c])))
            << i << " axis " << c;
        if (expected.gradient[c] == 0.f) {
          EXPECT_EQ(grad[i][c].item<float>(), 0.f);
          ++clamped_axes;
        }
      }
    }
    EXPECT_GT(clamped_axes, 100);  // the points were drawn so that many axes clamp

    // The reference samples with grid_sample(align_corners=True, padding_mode='border') on the [x][y][z] volume,
    // passing coordinates as [z, y, x] in [-1, 1]: the same values.
    const torch::Tensor lo = torch::tensor({grid.min.x(), grid.min.y(), grid.min.z()}, torch::kFloat).to(device);
    const torch::Tensor hi = torch::tensor({grid.max.x(), grid.max.y(), grid.max.z()}, torch::kFloat).to(device);
    const torch::Tensor normalized = ((points.detach() - lo) / (hi - lo) * 2 - 1).flip({1});
    const torch::Tensor reference = at::grid_sampler(sdf.values().unsqueeze(0).unsqueeze(0),
                                                     normalized.reshape({1, 1, 1, -1, 3}), /*bilinear*/ 0,
                                                     /*border*/ 1, /*align_corners=*/true)
                                        .reshape({-1})
                                        .cpu();
    EXPECT_LT((reference - got).abs().max().item<float>(), 1e-5f);
  }
}

class SdfTorchOnTheCpu : public testing::TestWithParam<SdfSampling> {};

INSTANTIATE_TEST_SUITE_P(BothWays, SdfTorchOnTheCpu, testing::Values(SdfSampling::automatic, SdfSampling::tensor_ops));

TEST_P(SdfTorchOnTheCpu, GradientMatchesFiniteDifferencesAndBatchesKeepTheirShape) {
  const SdfGrid grid = random_grid(8);
  const SdfTensor sdf(grid, c10::Device(c10::kCPU), GetParam());
  // Inside the box only: finite differences across the clamp border would see the kink.
  torch::Tensor inside = torch::rand({200, 3}, torch::TensorOptions().dtype(torch::kDouble));
  for (int c = 0; c < 3; ++c) inside.select(1, c).mul_(grid.max[c] - grid.min[c]).add_(grid.min[c]);
  torch::Tensor points = inside.clone().requires_grad_(true);  // double in, float32 arithmetic inside
  const torch::Tensor values = sdf.sample(points);
  EXPECT_EQ(values.scalar_type(), torch::kFloat);
  values.sum().backward();
  const double h = 1e-3;
  for (int c = 0; c < 3; ++c) {
    torch::Tensor step = torch::zeros({1, 3}, torch::kDouble);
    step[0][c] = h;
    const torch::Tensor fd = (sdf.sample(inside + step) - sdf.sample(inside - step)).to(torch::kDouble) / (2 * h);
    const torch::Tensor analytic = points.grad().select(1, c);
    // A central difference straddling a cell face mixes two slopes; compare where both sides share the cell.
    const torch::Tensor u = (inside.select(1, c) - grid.min[c]) / grid.spacing()[c];
    const torch::Tensor same_cell = (u - h / grid.spacing()[c]).floor() == (u + h / grid.spacing()[c]).floor();
    const double error = ((fd - analytic).abs() * same_cell).max().item<double>();
    EXPECT_LT(error, 2e-2) << "axis " << c;
    EXPECT_GT(same_cell.sum().item<int64_t>(), 150);
  }

  const torch::Tensor batch = test_points(grid, 60, 9).reshape({3, 20, 3});
  const torch::Tensor batched = sdf.sample(batch);
  ASSERT_EQ(batched.sizes(), torch::IntArrayRef({3, 20}));
  EXPECT_TRUE(torch::equal(batched.reshape({-1}), sdf.sample(batch.reshape({-1, 3}))));
  EXPECT_TRUE(torch::allclose(sample_sdf(grid, batch), batched));

  EXPECT_THROW(sdf.sample(torch::zeros({4, 2})), Error);
  EXPECT_THROW(sdf.sample(torch::zeros({4, 3}, torch::kLong)), Error);
  EXPECT_THROW(sdf.sample(torch::Tensor()), Error);
  SdfGrid broken = grid;
  broken.values.resize(3);
  EXPECT_THROW(SdfTensor(broken, c10::Device(c10::kCPU), GetParam()), Error);
}

// A clamped axis passes exactly 0 back even when inf flows in (a clamp's backward does), and the grid's values
// outlive the sampler that handed them out.
TEST_P(SdfTorchOnTheCpu, ClampedAxesStopInfiniteGradientsAndValuesOutliveTheSampler) {
  const SdfGrid grid = random_grid(3);
  at::Tensor values;
  {
    const SdfTensor sdf(grid, c10::Device(c10::kCPU), GetParam());
    const torch::Tensor points = torch::tensor({{-5.0f, 0.8f, -0.4f}}).requires_grad_(true);  // x far below min
    const torch::Tensor value = sdf.sample(points);
    value.backward(torch::full({1}, std::numeric_limits<float>::infinity()));
    EXPECT_EQ(points.grad()[0][0].item<float>(), 0.f);
    values = sdf.values();
  }
  EXPECT_EQ(values.numel(), static_cast<int64_t>(grid.values.size()));
  EXPECT_EQ(values.reshape({-1})[17].item<float>(), grid.values[17]);
}

TEST(SdfTorch, TheCpuSamplerRefusesSecondDerivatives) {
  const SdfGrid grid = random_grid(4);
  const SdfTensor sdf(grid, c10::Device(c10::kCPU));
  const torch::Tensor points = torch::tensor({{0.1f, 0.8f, -0.4f}}).requires_grad_(true);
  const torch::Tensor value = sdf.sample(points).sum();
  EXPECT_THROW(torch::autograd::grad({value}, {points}, {}, /*retain_graph=*/true, /*create_graph=*/true), Error);
  const torch::Tensor first = torch::autograd::grad({value}, {points})[0];
  EXPECT_TRUE(torch::isfinite(first).all().item<bool>());
}

}  // namespace
}  // namespace genzi::scene
