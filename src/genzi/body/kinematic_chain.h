#pragma once
// Forward kinematics down a tree of 4x4 transforms: world_j = world_parent(j) * local_j, world_0 = local_0.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <vector>

namespace genzi::body {

// tensor_ops on the CPU exists so that the other devices' arithmetic is tested on machines without them.
enum class ChainEvaluation { automatic, tensor_ops };

// local (B, J, 4, 4) floating point, parents[j] < j for j >= 1 (parents[0] is ignored) -> world (B, J, 4, 4).
// On the CPU (automatic) one autograd node walks the tree joint by joint, forwards and backwards: the chain as
// tensor ops is about a hundred small ops and their backward nodes a step, which cost far more in dispatch than
// the 55 4x4 products. Elsewhere one batched product per depth of the tree. Throws genzi::Error for bad shapes
// or parents. The CPU node has no second derivatives (its backward refuses to build a graph).
at::Tensor compose_down_the_tree(const at::Tensor& local, const std::vector<int64_t>& parents,
                                 ChainEvaluation evaluation = ChainEvaluation::automatic);

}  // namespace genzi::body
