#pragma once
// The Geman-McClure robust penalty as the reference's GMoF implements it (spec §6.5 item 2), per element:
//   rho(r) = rho0^2 * r^2 / (r^2 + rho0^2)
// It is quadratic (about r^2) for |r| << rho0 and saturates at rho0^2. The reference applies it to every
// coordinate separately: rho0 = 0.2 on the /512-normalised 2D joints, 1.0 on the (disabled) 3D-joint term.
#include <ATen/core/Tensor.h>

namespace genzi::body {

// Elementwise, any shape, differentiable; rho0 > 0 (throws genzi::Error otherwise).
at::Tensor geman_mcclure(const at::Tensor& residual, double rho0);

}  // namespace genzi::body
