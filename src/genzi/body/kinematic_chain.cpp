#include "genzi/body/kinematic_chain.h"

#include <ATen/ATen.h>
#include <ATen/Dispatch.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/types.h>
#include <torch/autograd.h>

#include <algorithm>
#include <string>

#include "genzi/core/error.h"

namespace genzi::body {
namespace {

// c = op(a) * op(b) for row-major 4x4 matrices, op the transpose where asked; `add` accumulates into c.
template <bool transpose_a, bool transpose_b, bool add, typename T>
void product(const T* a, const T* b, T* c) {
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) {
      T sum = 0;
      for (int k = 0; k < 4; ++k)
        sum += a[transpose_a ? 4 * k + r : 4 * r + k] * b[transpose_b ? 4 * col + k : 4 * k + col];
      c[4 * r + col] = add ? c[4 * r + col] + sum : sum;
    }
}

struct TreeWalk : torch::autograd::Function<TreeWalk> {
  // local: (B, J, 4, 4), contiguous, on the CPU.
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& local,
                            const std::vector<int64_t>* parents) {
    const int64_t batch = local.size(0), joints = local.size(1);
    at::Tensor world = at::empty_like(local);
    AT_DISPATCH_FLOATING_TYPES(local.scalar_type(), "compose_down_the_tree", [&] {
      for (int64_t b = 0; b < batch; ++b) {
        const scalar_t* l = local.data_ptr<scalar_t>() + b * joints * 16;
        scalar_t* w = world.data_ptr<scalar_t>() + b * joints * 16;
        std::copy(l, l + 16, w);
        for (int64_t j = 1; j < joints; ++j)
          product<false, false, false>(w + (*parents)[std::size_t(j)] * 16, l + j * 16, w + j * 16);
      }
    });
    ctx->save_for_backward({local, world});
    ctx->saved_data["parents"] = *parents;
    return world;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_world) {
    require(!at::GradMode::is_enabled(), "second derivatives of the kinematic chain are not available on the CPU",
            {.field = "create_graph", .value = "true", .expected = "false"});
    const auto saved = ctx->get_saved_variables();
    const at::Tensor& local = saved[0];
    const at::Tensor& world = saved[1];
    const std::vector<int64_t> parents = ctx->saved_data["parents"].toIntVector();
    const int64_t batch = local.size(0), joints = local.size(1);
    // The upstream gradient of each world transform, plus what its children pass up to it.
    at::Tensor accumulated = grad_world[0].to(local.scalar_type()).contiguous().clone();
    at::Tensor grad_local = at::empty_like(local);
    AT_DISPATCH_FLOATING_TYPES(local.scalar_type(), "compose_down_the_tree_backward", [&] {
      for (int64_t b = 0; b < batch; ++b) {
        const scalar_t* l = local.data_ptr<scalar_t>() + b * joints * 16;
        const scalar_t* w = world.data_ptr<scalar_t>() + b * joints * 16;
        scalar_t* g = accumulated.data_ptr<scalar_t>() + b * joints * 16;
        scalar_t* out = grad_local.data_ptr<scalar_t>() + b * joints * 16;
        for (int64_t j = joints - 1; j >= 1; --j) {
          const int64_t p = parents[std::size_t(j)];
          product<true, false, false>(w + p * 16, g + j * 16, out + j * 16);  // d/d local_j = world_pᵀ G_j
          product<false, true, true>(g + j * 16, l + j * 16, g + p * 16);  // d/d world_p += G_j local_jᵀ
        }
        std::copy(g, g + 16, out);
      }
    });
    return {grad_local, at::Tensor()};
  }
};

// One batched product per depth: each level's parents are gathered from the level above.
at::Tensor compose_by_levels(const at::Tensor& local, const std::vector<int64_t>& parents) {
  const auto num_joints = static_cast<int64_t>(parents.size());
  std::vector<int64_t> depth(parents.size(), 0);
  for (int64_t j = 1; j < num_joints; ++j) depth[std::size_t(j)] = depth[std::size_t(parents[std::size_t(j)])] + 1;
  const int64_t deepest = *std::max_element(depth.begin(), depth.end());

  // slot[j]: where G_j sits in the concatenation of the levels; the parents of a level are the level above.
  const at::TensorOptions index_options = at::TensorOptions().dtype(at::kLong).device(local.device());
  std::vector<int64_t> slot(parents.size(), 0);
  std::vector<at::Tensor> composed{local.narrow(1, 0, 1)};
  int64_t level_start = 0, next_slot = 1;
  for (int64_t level = 1; level <= deepest; ++level) {
    std::vector<int64_t> members, parent_rows;
    for (int64_t j = 1; j < num_joints; ++j) {
      if (depth[std::size_t(j)] != level) continue;
      members.push_back(j);
      parent_rows.push_back(slot[std::size_t(parents[std::size_t(j)])] - level_start);
      slot[std::size_t(j)] = next_slot++;
    }
    level_start = next_slot - static_cast<int64_t>(members.size());
    const at::Tensor parent_world = composed.back().index_select(1, torch::tensor(parent_rows, index_options));
    composed.push_back(at::matmul(parent_world, local.index_select(1, torch::tensor(members, index_options))));
  }
  return at::cat(composed, 1).index_select(1, torch::tensor(slot, index_options));
}

}  // namespace

at::Tensor compose_down_the_tree(const at::Tensor& local, const std::vector<int64_t>& parents,
                                 ChainEvaluation evaluation) {
  const auto num_joints = static_cast<int64_t>(parents.size());
  require(local.defined() && local.dim() == 4 && local.size(1) == num_joints && num_joints > 0 &&
              local.size(2) == 4 && local.size(3) == 4 && local.is_floating_point(),
          "the local transforms must be (B, J, 4, 4) floating point, one per parent entry",
          {.field = "local", .expected = "(B, " + std::to_string(num_joints) + ", 4, 4)"});
  for (int64_t j = 1; j < num_joints; ++j) {
    const int64_t p = parents[std::size_t(j)];
    require(p >= 0 && p < j, "a joint's parent must come before it",
            {.field = "parents[" + std::to_string(j) + "]", .value = std::to_string(p),
             .expected = "0 <= parent < " + std::to_string(j)});
  }
  const bool walk = local.device().is_cpu() && evaluation == ChainEvaluation::automatic &&
                    (local.scalar_type() == at::kFloat || local.scalar_type() == at::kDouble);
  if (walk) return TreeWalk::apply(local.contiguous(), &parents);
  return compose_by_levels(local, parents);
}

}  // namespace genzi::body
