#pragma once
// The last step of linear blend skinning: each vertex's transform is the weighted sum of its joints' transforms,
// T_v = sum_j weights[v, j] * A_j with A_j the top 3 rows [R | t], applied to the corrected rest vertex,
// posed_v = T_v [p_v; 1].
// A body model's weights are sparse (a vertex follows a few joints; the rest of its 55 entries are exact zeros),
// so on the CPU one autograd node runs over the non-zero entries only and applies the transforms in the same pass,
// forwards and backwards. As a dense product plus the tensor ops of the application it was over half of a fit
// pass (genzi_body_bench FitPass/1: 6.1 -> 3.3 ms): BLAS packs the (V, J) matrix on every call, forwards and
// backwards, and the reduction over each 3x3 block is slow as a tensor op. Skipping exact zeros changes no value
// beyond the order of the additions.
#include <ATen/core/Tensor.h>

#include <cstdint>

namespace genzi::body {

// tensor_ops on the CPU exists so that the other devices' arithmetic is tested on machines without them.
enum class SkinningEvaluation { automatic, tensor_ops };

struct SkinningWeights {
  at::Tensor dense;  // (V, J) as the model stores them
  // The non-zero entries row by row (CSR), on the CPU, when they are few enough to pay (see skinning_weights):
  // row v's entries are offsets[v] .. offsets[v + 1] - 1 of joints and values. Undefined otherwise.
  at::Tensor offsets;  // (V + 1) int64
  at::Tensor joints;   // (nnz) int64
  at::Tensor values;   // (nnz), the dtype of dense
  bool sparse() const { return offsets.defined(); }
};

// The weights with their non-zero entries listed, when they sit on the CPU and at most a quarter of them are
// non-zero; otherwise the dense matrix alone.
SkinningWeights skinning_weights(const at::Tensor& weights);

// weights (V, J); transforms (B, J, 3, 4), each joint's [R | t] (rest position already taken out); rest_vertices
// (B, V, 3); both of the weights' dtype and device -> posed vertices (B, V, 3). The sparse node has no second
// derivatives (its backward refuses to build a graph). Throws genzi::Error for mismatched shapes.
at::Tensor skin_vertices(const SkinningWeights& weights, const at::Tensor& transforms, const at::Tensor& rest_vertices,
                         SkinningEvaluation evaluation = SkinningEvaluation::automatic);

}  // namespace genzi::body
