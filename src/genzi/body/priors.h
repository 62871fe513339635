#pragma once
// The pose and shape priors exactly as the reference implements them (spec §6.5 items 3, 4, 8), as
// differentiable libtorch functions. Each reduces only its trailing "entries" dimensions and keeps the
// leading (batch) ones, so a batch of independent fits gets one value per fit; with a single fit the
// result is the reference's scalar.
#include <ATen/core/Tensor.h>

#include <array>
#include <cstdint>

namespace genzi::body {

// One entry of the angle prior: SMPL-X joint `joint` (1..21; body-pose row joint - 1), axis (0 x, 1 y, 2 z).
struct AnglePriorEntry {
  enum class Rule { positive, negative, magnitude };  // relu(+theta), relu(-theta), |theta|
  int64_t joint;
  int64_t axis;
  Rule rule;
};
inline constexpr int64_t kNumAnglePriorEntries = 27;  // 16 one-sided + 11 magnitude entries
// The reference's table (spec §6.5 item 8), one-sided entries first, then the magnitude entries.
extern const std::array<AnglePriorEntry, kNumAnglePriorEntries> kAnglePriorEntries;

// body_pose (..., 21, 3) or (..., 63) axis-angle -> (...): the mean over the 27 entries of relu(+-theta) and
// |theta|, which penalise bending knees, elbows and spine the wrong way and any rotation of the feet, the head
// and the wrists' y axis.
at::Tensor angle_prior(const at::Tensor& body_pose);

// z (..., 32) -> (...): mean(z^2) over the latent, i.e. |z|^2 / 32 (the reference's VPoser prior).
at::Tensor vposer_latent_prior(const at::Tensor& z);

// For fits without VPoser: body_pose (..., 21, 3) or (..., 63) -> (...): mean(theta^2) over the 63 numbers,
// i.e. |theta|^2 / 63, normalised like the latent prior (a mean over the optimised numbers) so that one
// weight schedule reads the same in both pose spaces.
at::Tensor axis_angle_pose_prior(const at::Tensor& body_pose);

inline constexpr double kBeta0Weight = 0.5;  // the reference's beta0_weight
// betas (..., n) -> (...): mean over the n betas of (m * beta)^2 with m = [beta0_weight, 1, ..., 1];
// for n = 10 that is (0.25 beta0^2 + sum_{k>=1} beta_k^2) / 10.
at::Tensor betas_prior(const at::Tensor& betas, double beta0_weight = kBeta0Weight);

}  // namespace genzi::body
