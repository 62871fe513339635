#pragma once
// Batched, differentiable rotation conversions on libtorch tensors (any device, float32 or float64).
// Leading dimensions are free: (..., 3) axis-angle, (..., 3, 3) matrices, (..., 6) continuous 6D.
// Matrices act on column vectors (x' = R x). Everything here is built from autograd-aware ops.
#include <ATen/core/Tensor.h>

namespace genzi::body {

// Rodrigues' formula exactly as smplx's batch_rodrigues: angle = |r + 1e-8| (the shift keeps the zero
// vector differentiable), axis = r / angle, R = I + sin(angle) K + (1 - cos(angle)) K^2.
at::Tensor axis_angle_to_matrix(const at::Tensor& axis_angle);

// The inverse, robust over the whole range: through a quaternion chosen by Shepperd's largest-diagonal
// branch (so it stays accurate near pi, where the trace formula loses all precision), then
// angle = 2 atan2(|v|, w) with w >= 0, so angles lie in [0, pi]. Near the identity the axis factor
// angle / |v| falls back to its limit 2 / w. At exactly pi the sign of the axis is arbitrary.
at::Tensor matrix_to_axis_angle(const at::Tensor& matrix);

// Zhou et al.'s continuous 6D representation as VPoser and the reference fit use it (model-facts §5):
// the 6 numbers are a row-major 3x2 block, a1 = (x0, x2, x4), a2 = (x1, x3, x5);
// b1 = a1 / |a1|, b2 = normalise(a2 - (b1 . a2) b1), b3 = b1 x b2, R = [b1 b2 b3] as columns.
at::Tensor rotation_6d_to_matrix(const at::Tensor& six_d);

// The first two columns of R, flattened row-major: [R00, R01, R10, R11, R20, R21]. Inverse of the above
// for rotation matrices.
at::Tensor matrix_to_rotation_6d(const at::Tensor& matrix);

}  // namespace genzi::body
