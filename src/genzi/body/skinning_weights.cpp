#include "genzi/body/skinning_weights.h"

#include <ATen/ATen.h>
#include <ATen/Dispatch.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/types.h>

#include <array>
#include <fmt/format.h>
#include <initializer_list>
#include <string>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"

namespace genzi::body {
namespace {

// T_v = sum over the vertex's entries of value * A_joint, 12 numbers row-major.
template <typename T>
std::array<T, 12> vertex_transform(const T* transforms, const int64_t* offsets, const int64_t* joint, const T* value,
                                   int64_t v) {
  std::array<T, 12> m{};
  for (int64_t e = offsets[v]; e < offsets[v + 1]; ++e) {
    const T* a = transforms + joint[e] * 12;
    for (int k = 0; k < 12; ++k) m[std::size_t(k)] += value[e] * a[k];
  }
  return m;
}

struct SparseSkinning : torch::autograd::Function<SparseSkinning> {
  // transforms (B, J, 12) and rest (B, V, 3), contiguous, on the CPU; the CSR arrays as in SkinningWeights.
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& transforms, const at::Tensor& rest,
                            const at::Tensor& row_offsets, const at::Tensor& joint_ids, const at::Tensor& values) {
    const int64_t batch = transforms.size(0), joints = transforms.size(1), vertices = rest.size(1);
    at::Tensor posed = at::empty({batch, vertices, 3}, rest.options());
    const int64_t* offsets = row_offsets.data_ptr<int64_t>();
    const int64_t* joint = joint_ids.data_ptr<int64_t>();
    AT_DISPATCH_FLOATING_TYPES(transforms.scalar_type(), "skin_vertices", [&] {
      const scalar_t* value = values.data_ptr<scalar_t>();
      for (int64_t b = 0; b < batch; ++b) {
        const scalar_t* a = transforms.data_ptr<scalar_t>() + b * joints * 12;
        const scalar_t* p = rest.data_ptr<scalar_t>() + b * vertices * 3;
        scalar_t* out = posed.data_ptr<scalar_t>() + b * vertices * 3;
        for (int64_t v = 0; v < vertices; ++v) {
          const std::array<scalar_t, 12> m = vertex_transform(a, offsets, joint, value, v);
          for (int r = 0; r < 3; ++r)
            out[v * 3 + r] = m[4 * r] * p[v * 3] + m[4 * r + 1] * p[v * 3 + 1] + m[4 * r + 2] * p[v * 3 + 2] + m[4 * r + 3];
        }
      }
    });
    ctx->save_for_backward({transforms, rest});
    ctx->saved_data["row_offsets"] = row_offsets;
    ctx->saved_data["joint_ids"] = joint_ids;
    ctx->saved_data["values"] = values;
    return posed;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_posed) {
    require(!at::GradMode::is_enabled(), "second derivatives of the skinning are not available on the CPU",
            {.field = "create_graph", .value = "true", .expected = "false"});
    const auto saved = ctx->get_saved_variables();
    const at::Tensor& transforms = saved[0];
    const at::Tensor& rest = saved[1];
    const at::Tensor row_offsets = ctx->saved_data["row_offsets"].toTensor();
    const at::Tensor joint_ids = ctx->saved_data["joint_ids"].toTensor();
    const at::Tensor values = ctx->saved_data["values"].toTensor();
    const at::Tensor grad = grad_posed[0].to(rest.scalar_type()).contiguous();
    const int64_t batch = transforms.size(0), joints = transforms.size(1), vertices = rest.size(1);
    at::Tensor grad_transforms = at::zeros_like(transforms);
    at::Tensor grad_rest = at::empty_like(rest);
    const int64_t* offsets = row_offsets.data_ptr<int64_t>();
    const int64_t* joint = joint_ids.data_ptr<int64_t>();
    AT_DISPATCH_FLOATING_TYPES(grad.scalar_type(), "skin_vertices_backward", [&] {
      const scalar_t* value = values.data_ptr<scalar_t>();
      for (int64_t b = 0; b < batch; ++b) {
        const scalar_t* a = transforms.data_ptr<scalar_t>() + b * joints * 12;
        const scalar_t* p = rest.data_ptr<scalar_t>() + b * vertices * 3;
        const scalar_t* g = grad.data_ptr<scalar_t>() + b * vertices * 3;
        scalar_t* ga = grad_transforms.data_ptr<scalar_t>() + b * joints * 12;
        scalar_t* gp = grad_rest.data_ptr<scalar_t>() + b * vertices * 3;
        for (int64_t v = 0; v < vertices; ++v) {
          const std::array<scalar_t, 12> m = vertex_transform(a, offsets, joint, value, v);
          const scalar_t* gv = g + v * 3;
          for (int c = 0; c < 3; ++c) gp[v * 3 + c] = m[c] * gv[0] + m[4 + c] * gv[1] + m[8 + c] * gv[2];
          // d posed_r / d T_v[r][c] = [p_v; 1][c], spread over the vertex's joints by their weights.
          const std::array<scalar_t, 4> homogeneous = {p[v * 3], p[v * 3 + 1], p[v * 3 + 2], scalar_t(1)};
          for (int64_t e = offsets[v]; e < offsets[v + 1]; ++e) {
            scalar_t* gj = ga + joint[e] * 12;
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 4; ++c) gj[4 * r + c] += value[e] * gv[r] * homogeneous[std::size_t(c)];
          }
        }
      }
    });
    return {grad_transforms, grad_rest, at::Tensor(), at::Tensor(), at::Tensor()};
  }
};

}  // namespace

SkinningWeights skinning_weights(const at::Tensor& weights) {
  require(weights.defined() && weights.dim() == 2, "skinning weights must be a (V, J) matrix",
          {.field = "weights", .value = weights.defined() ? tensor_text(weights) : "undefined", .expected = "(V, J)"});
  SkinningWeights out;
  out.dense = weights;
  if (!weights.device().is_cpu()) return out;
  const at::Tensor nonzero = weights.detach().ne(0);
  if (nonzero.sum().item<int64_t>() * 4 > weights.numel()) return out;
  const at::Tensor per_row = nonzero.sum(1);
  out.offsets = at::cat({at::zeros({1}, per_row.options()), per_row.cumsum(0)}).contiguous();
  const at::Tensor entries = nonzero.nonzero();  // row-major order: by vertex, then by joint
  out.joints = entries.select(1, 1).contiguous();
  out.values = weights.detach().index({entries.select(1, 0), entries.select(1, 1)}).contiguous();
  return out;
}

at::Tensor skin_vertices(const SkinningWeights& weights, const at::Tensor& transforms, const at::Tensor& rest_vertices,
                         SkinningEvaluation evaluation) {
  const at::Tensor& w = weights.dense;
  auto matches = [&](const at::Tensor& t, int64_t rows, std::initializer_list<int64_t> tail) {
    if (!t.defined() || t.dim() != 2 + int64_t(tail.size()) || t.size(1) != rows) return false;
    if (t.scalar_type() != w.scalar_type() || t.device() != w.device()) return false;
    int64_t d = 2;
    for (int64_t size : tail)
      if (t.size(d++) != size) return false;
    return true;
  };
  const std::string types = fmt::format("{} on {}", c10::toString(w.scalar_type()), w.device().str());
  require(matches(transforms, w.size(1), {3, 4}), "joint transforms do not match the skinning weights",
          {.field = "transforms", .value = transforms.defined() ? tensor_text(transforms) : "undefined",
           .expected = fmt::format("(B, {}, 3, 4) {}", w.size(1), types)});
  require(matches(rest_vertices, w.size(0), {3}) && rest_vertices.size(0) == transforms.size(0),
          "rest vertices do not match the skinning weights",
          {.field = "rest_vertices", .value = rest_vertices.defined() ? tensor_text(rest_vertices) : "undefined",
           .expected = fmt::format("({}, {}, 3) {}", transforms.size(0), w.size(0), types)});
  const int64_t batch = transforms.size(0);
  if (weights.sparse() && evaluation == SkinningEvaluation::automatic)
    return SparseSkinning::apply(transforms.reshape({batch, -1, 12}).contiguous(), rest_vertices.contiguous(),
                                 weights.offsets, weights.joints, weights.values);
  // Done elementwise: a batched matmul of V tiny 3x4 by 4x1 products costs ~20x more on the CPU.
  const at::Tensor per_vertex = at::matmul(w, transforms.reshape({batch, -1, 12})).view({batch, -1, 3, 4});
  return (per_vertex.narrow(3, 0, 3) * rest_vertices.unsqueeze(2)).sum(3) + per_vertex.select(3, 3);
}

}  // namespace genzi::body
