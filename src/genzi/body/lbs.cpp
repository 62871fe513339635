#include "genzi/body/lbs.h"

#include <torch/types.h>

#include <algorithm>

#include "genzi/body/kinematic_chain.h"
#include "genzi/core/error.h"

namespace genzi::body {

namespace {

// rows (B, K) times matrix (K, N) -> (B, N). One row goes through a matrix-vector product: BLAS's GEMM packs the
// whole matrix into its panels on every call, which for a single row costs several times the product itself
// (the fit's pose correctives: 3.5 ms forward and backward as a GEMM, 0.6 ms as a GEMV).
at::Tensor rows_times(const at::Tensor& rows, const at::Tensor& matrix) {
  if (rows.size(0) == 1) return at::mv(matrix.t(), rows[0]).unsqueeze(0);
  return at::mm(rows, matrix);
}

}  // namespace

// Both as one plain matrix product: einsum lowers these contractions to batched products with copies of the
// (V, 3, L) directions, several times slower on the CPU.
at::Tensor blend_shapes(const at::Tensor& coeffs, const at::Tensor& dirs) {
  const int64_t components = dirs.size(2);
  return rows_times(coeffs, dirs.reshape({-1, components}).t()).view({coeffs.size(0), dirs.size(0), 3});
}

at::Tensor vertices_to_joints(const at::Tensor& regressor, const at::Tensor& vertices) {
  return at::matmul(regressor, vertices);
}

JointBlend joint_blend(const at::Tensor& regressor, const at::Tensor& v_template, const at::Tensor& shape_dirs) {
  const int64_t components = shape_dirs.size(2);
  JointBlend out;
  out.rest = at::matmul(regressor, v_template).contiguous();
  out.shape_dirs =
      at::matmul(regressor, shape_dirs.reshape({shape_dirs.size(0), -1})).view({-1, 3, components}).contiguous();
  return out;
}

at::Tensor blend_joints(const JointBlend& joints, const at::Tensor& coeffs) {
  return joints.rest + blend_shapes(coeffs, joints.shape_dirs);
}

RigidTransforms batch_rigid_transform(const at::Tensor& rot_mats, const at::Tensor& joints,
                                      const std::vector<int64_t>& parents) {
  const int64_t num_joints = joints.size(1);
  require(static_cast<int64_t>(parents.size()) == num_joints && rot_mats.size(1) == num_joints,
          "batch_rigid_transform: joints, rotations and parents disagree",
          {.value = std::to_string(parents.size()) + " parents", .expected = std::to_string(num_joints)});
  const at::Tensor column = joints.unsqueeze(-1);  // (B, J, 3, 1)
  const std::vector<int64_t> tail(parents.begin() + 1, parents.end());
  const at::Tensor parent_index = torch::tensor(tail, at::TensorOptions().dtype(at::kLong)).to(joints.device());
  const at::Tensor relative_joints =
      at::cat({column.narrow(1, 0, 1), column.narrow(1, 1, num_joints - 1) - column.index_select(1, parent_index)}, 1);

  // [R | t] with the bottom row (0, 0, 0, 1).
  const at::Tensor local = at::cat({at::constant_pad_nd(rot_mats.reshape({-1, 3, 3}), {0, 0, 0, 1}, 0),
                                    at::constant_pad_nd(relative_joints.reshape({-1, 3, 1}), {0, 0, 0, 1}, 1)},
                                   2)
                               .reshape({-1, num_joints, 4, 4});
  const at::Tensor world = compose_down_the_tree(local, parents);  // (B, J, 4, 4)

  RigidTransforms out;
  out.posed_joints = world.narrow(2, 0, 3).select(3, 3);
  // Subtract G_j [J_j; 0] from the translation so the transform applies to rest-pose coordinates.
  const at::Tensor rest_homogeneous = at::constant_pad_nd(column, {0, 0, 0, 1}, 0);  // (B, J, 4, 1)
  out.relative = world - at::constant_pad_nd(at::matmul(world, rest_homogeneous), {3, 0, 0, 0, 0, 0, 0, 0}, 0);
  return out;
}

LbsResult lbs(const at::Tensor& shape_coeffs, const at::Tensor& rot_mats, const at::Tensor& v_template,
              const at::Tensor& shape_dirs, const at::Tensor& posedirs, const JointBlend& joints,
              const std::vector<int64_t>& parents, const SkinningWeights& weights,
              const at::Tensor& constant_correctives) {
  const int64_t batch = std::max(shape_coeffs.size(0), rot_mats.size(0));

  // 1. Shape blend and the rest joints it implies.
  const at::Tensor v_shaped = v_template + blend_shapes(shape_coeffs, shape_dirs);
  const at::Tensor rest_joints = blend_joints(joints, shape_coeffs);

  // 2. Pose correctives, linear in the entries of R_j - I of every non-root joint.
  const at::Tensor identity = at::eye(3, v_template.options());
  const int64_t corrective_joints = posedirs.size(0) / 9;
  const at::Tensor pose_feature = (rot_mats.narrow(1, 1, corrective_joints) - identity).reshape({batch, -1});
  at::Tensor v_posed = rows_times(pose_feature, posedirs).view({batch, -1, 3}) + v_shaped;
  if (constant_correctives.defined()) v_posed = v_posed + constant_correctives;

  // 3. Kinematic chain.
  RigidTransforms rigid = batch_rigid_transform(rot_mats, rest_joints, parents);

  // 4. Skinning: blend the top 3 rows [R | t] of the transforms per vertex and apply them to the corrected rest
  // vertex.
  const at::Tensor posed = skin_vertices(weights, rigid.relative.narrow(2, 0, 3), v_posed);

  return {.vertices = posed, .joints = rigid.posed_joints, .rest_joints = rest_joints};
}

at::Tensor vertices_to_landmarks(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& face_idx,
                                 const at::Tensor& bary) {
  const int64_t batch = vertices.size(0);
  const at::Tensor corners = faces.index_select(0, face_idx.reshape({-1})).reshape({-1});  // (L*3)
  const at::Tensor corner_points = vertices.index_select(1, corners).view({batch, -1, 3, 3});  // (B, L, 3, 3)
  return at::einsum("blfi,lf->bli", {corner_points, bary});
}

}  // namespace genzi::body
