#pragma once
// The reference's fixed starting values for a fit (spec §6.2): the VPoser latent z0 (§13.1) and the body's
// initial placement rotation R0 (§2.5), with R0's 6D form for the global_orient parameter.
#include <ATen/core/Tensor.h>
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "genzi/body/vposer.h"

namespace genzi::body {

// z0 = numpy.random.RandomState(1).randn(32), cast to float32; the same for every fit.
inline constexpr std::uint32_t kInitialLatentSeed = 1;
std::array<float, kVposerLatentDim> initial_vposer_latent();
at::Tensor initial_vposer_latent_tensor(const at::TensorOptions& options);  // (1, 32), the float32 values

// R0 from rotation_axes and rotation_angles (degrees): one elementary right-handed rotation per axis, applied
// in order, each new one multiplied on the left, so "xz" with [t1, t2] gives R_z(t2) R_x(t1).
// Throws genzi::Error for letters other than x, y, z or an angle count that differs from the axis count.
Eigen::Matrix3d placement_rotation(std::string_view axes, std::span<const double> angles_deg);

// The reference's presets (z-up scenes; SMPL-X is y-up and faces +z).
inline constexpr std::string_view kPlacementAxes = "xz";
inline constexpr std::array<double, 2> kSketchfabPlacementAngles = {90.0, -90.0};  // faces world -x
inline constexpr std::array<double, 2> kProxsPlacementAngles = {90.0, 90.0};       // faces world +x

// R0 as the (1, 6) global_orient parameter: [R00, R01, R10, R11, R20, R21] (matrix_to_rotation_6d).
at::Tensor initial_global_orient_6d(std::string_view axes, std::span<const double> angles_deg,
                                    const at::TensorOptions& options);

}  // namespace genzi::body
