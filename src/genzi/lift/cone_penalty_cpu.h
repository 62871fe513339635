#pragma once
// The cone distance-field penalty of self-penetration (self_penetration.h) on the CPU as one autograd node: the
// value and its gradient in one pass over the pairs, in double whatever the vertices' dtype. As tensor ops the
// penalty is about a hundred small ops and as many backward nodes a fit step, which cost far more in dispatch than
// the arithmetic on a few hundred pairs.
#include <ATen/core/Tensor.h>

#include "genzi/lift/self_penetration.h"

namespace genzi::lift {

// vertices (V, 3) float or double on the CPU; corners (Q, 2, 3) int64 vertex indices of (receiving triangle,
// intruding triangle) for each directed pair, all in range (the caller checks). Returns the scalar
// sum over q of sum over the intruder's three vertices x of phi(x; receiver)^2, the same function as the tensor
// ops in self_penetration.cpp. No second derivatives (the backward refuses to build a graph).
at::Tensor cone_penalty_on_cpu(const at::Tensor& vertices, const at::Tensor& corners,
                               const SelfPenetrationOptions& options);

}  // namespace genzi::lift
