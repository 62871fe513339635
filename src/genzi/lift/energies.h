#pragma once
// The fit's data and scene energies exactly as the reference computes them (spec §6.5 items 1, 2, 5, 6, 9, 10).
// The pose and shape priors live in body/priors.h, self-penetration in self_penetration.h. Every function is
// differentiable libtorch, in the inputs' dtype (float32 in fits, float64 in the gradient tests).
#include <ATen/core/Tensor.h>

namespace genzi::lift {

// L_VS = max(0, tau - sum_i w_i) for view weights w (Kv). The caller applies it only when Kv >= tau.
at::Tensor view_count_energy(const at::Tensor& view_weights, double tau);

// L_S = sum_i (w_i / sum w) sum_j c_ij sum_{x,y} rho(xhat_ijd - x_ijd), rho = Geman-McClure(rho0) per coordinate.
// projected, targets: (Kv, J, 2) normalised coordinates; confidences: (Kv, J) raw scores; view_weights: (Kv).
at::Tensor joint2d_energy(const at::Tensor& projected, const at::Tensor& targets, const at::Tensor& confidences,
                          const at::Tensor& view_weights, double rho0);

// Both scene terms from the SDF values psi (V) at the vertices and the margin theta (spec items 5 and 6):
//   intersect = mean over {psi < theta} of (theta - psi), 0 when that set is empty;
//   nocontact = min psi - theta when the set is empty, else 0.
// The inactive one is a constant 0 without gradient. Throws genzi::Error unless sdf_values is (V), V > 0.
struct SceneEnergies {
  at::Tensor intersect;
  at::Tensor nocontact;
  int64_t penetrating = 0;  // |{psi < theta}|
};
SceneEnergies scene_energies(const at::Tensor& sdf_values, double theta);

// mean(sigmoid(10 (t_z - p_z))) for the translation's z and the interaction point's z.
at::Tensor floating_energy(const at::Tensor& transl, double point_z);

// mean over joints of sum_xyz rho(J - J_init), rho = Geman-McClure(rho0); joints, joints_init: (N, 3).
at::Tensor joint3d_energy(const at::Tensor& joints, const at::Tensor& joints_init, double rho0);

}  // namespace genzi::lift
