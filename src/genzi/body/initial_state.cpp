#include "genzi/body/initial_state.h"

#include <torch/types.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>

#include "genzi/body/numpy_random.h"
#include "genzi/body/rotations.h"
#include "genzi/core/error.h"

namespace genzi::body {

std::array<float, kVposerLatentDim> initial_vposer_latent() {
  const std::vector<double> draws = NumpyLegacyRandom(kInitialLatentSeed).randn(kVposerLatentDim);
  std::array<float, kVposerLatentDim> z{};
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = static_cast<float>(draws[i]);
  return z;
}

at::Tensor initial_vposer_latent_tensor(const at::TensorOptions& options) {
  const std::array<float, kVposerLatentDim> z = initial_vposer_latent();
  return at::tensor(at::ArrayRef<float>(z.data(), z.size())).view({1, kVposerLatentDim}).to(options);
}

Eigen::Matrix3d placement_rotation(std::string_view axes, std::span<const double> angles_deg) {
  require(axes.size() == angles_deg.size(), "placement rotation needs one angle per axis",
          {.field = "rotation_angles", .value = std::to_string(angles_deg.size()) + " angles",
           .expected = std::to_string(axes.size()) + " (one per letter of '" + std::string(axes) + "')"});
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < axes.size(); ++i) {
    Eigen::Vector3d axis;
    switch (axes[i]) {
      case 'x': axis = Eigen::Vector3d::UnitX(); break;
      case 'y': axis = Eigen::Vector3d::UnitY(); break;
      case 'z': axis = Eigen::Vector3d::UnitZ(); break;
      default:
        throw Error("unknown rotation axis", {.field = "rotation_axes", .value = std::string(axes),
                                              .expected = "letters x, y, z"});
    }
    const double radians = angles_deg[i] * std::numbers::pi / 180.0;
    r = Eigen::AngleAxisd(radians, axis).toRotationMatrix() * r;
  }
  return r;
}

at::Tensor initial_global_orient_6d(std::string_view axes, std::span<const double> angles_deg,
                                    const at::TensorOptions& options) {
  const Eigen::Matrix3d r = placement_rotation(axes, angles_deg);
  at::Tensor m = at::empty({1, 3, 3}, at::TensorOptions().dtype(at::kDouble));
  auto a = m.accessor<double, 3>();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a[0][i][j] = r(i, j);
  }
  return matrix_to_rotation_6d(m).to(options);
}

}  // namespace genzi::body
