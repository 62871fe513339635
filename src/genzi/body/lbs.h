#pragma once
// Linear blend skinning as stateless tensor functions, one per step of smplx's lbs.py, with the same
// shapes and the same arithmetic up to regrouping (the rest joints, joint_blend) and skipped zero weights
// (skinning_weights.h), so float32 results agree with smplx 0.1.28 to rounding.
// B = batch, V = vertices, J = joints, L = shape coefficients, P = (J-1)*9 pose-corrective features.
// Axis-angle -> matrix (smplx's batch_rodrigues) is axis_angle_to_matrix in rotations.h.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <vector>

#include "genzi/body/skinning_weights.h"

namespace genzi::body {

// Per-vertex displacement of the shape blend: out[b, m, k] = sum_l coeffs[b, l] * dirs[m, k, l].
// coeffs (B, L), dirs (V, 3, L) -> (B, V, 3).
at::Tensor blend_shapes(const at::Tensor& coeffs, const at::Tensor& dirs);

// Joints regressed from vertices: out[b, j, k] = sum_i regressor[j, i] * vertices[b, i, k].
// regressor (J, V), vertices (B, V, 3) -> (B, J, 3).
at::Tensor vertices_to_joints(const at::Tensor& regressor, const at::Tensor& vertices);

// The rest joints as a blend of their own: regressor * (v_template + shape blend) regrouped into
// regressor * v_template + (regressor * shape_dirs) * coeffs, both products taken once. A pass then blends 165
// numbers instead of regressing 10,475 vertices forwards and backwards (BLAS packs the (J, V) regressor on each
// call); the values agree with smplx's order to rounding.
struct JointBlend {
  at::Tensor rest;        // (J, 3): the template's joints
  at::Tensor shape_dirs;  // (J, 3, L)
};
// regressor (J, V), v_template (V, 3), shape_dirs (V, 3, L).
JointBlend joint_blend(const at::Tensor& regressor, const at::Tensor& v_template, const at::Tensor& shape_dirs);
// coeffs (B, L) -> (B, J, 3).
at::Tensor blend_joints(const JointBlend& joints, const at::Tensor& coeffs);

struct RigidTransforms {
  at::Tensor posed_joints;  // (B, J, 3): joint positions after posing (the chain's translations)
  at::Tensor relative;      // (B, J, 4, 4): world transform of each joint minus its rest position, so that
                            // relative[j] * [v_rest; 1] poses a vertex bound rigidly to joint j
};

// Forward kinematics down the tree: G_j = G_parent(j) * [R_j | J_j - J_parent(j)], G_0 = [R_0 | J_0].
// rot_mats (B, J, 3, 3), joints (B, J, 3) rest joints, parents[j] < j with parents[0] = -1.
RigidTransforms batch_rigid_transform(const at::Tensor& rot_mats, const at::Tensor& joints,
                                      const std::vector<int64_t>& parents);

struct LbsResult {
  at::Tensor vertices;  // (B, V, 3) posed, before any translation
  at::Tensor joints;    // (B, J, 3) posed kinematic joints
  at::Tensor rest_joints;  // (B, J, 3) J(beta): joints of the shaped rest mesh (the pivots of the rotations)
};

// The whole skinning: shape blend, joint regression (as joint_blend), pose correctives from (R_j - I) for
// j >= 1, kinematic chain, then vertices = sum_j weights[v, j] * relative_j applied to the corrected vertex.
// shape_coeffs (B, L), rot_mats (B, J, 3, 3), v_template (V, 3), shape_dirs (V, 3, L),
// posedirs (P, V*3), joints = joint_blend(regressor (J, V), v_template, shape_dirs),
// weights = skinning_weights(lbs_weights (V, J)).
// posedirs may also hold only the rows of joints 1..k (P = 9k) when the correctives of the joints after k never
// change: their sum is then passed once as constant_correctives (V, 3) (BodyModel::with_constant_joints).
LbsResult lbs(const at::Tensor& shape_coeffs, const at::Tensor& rot_mats, const at::Tensor& v_template,
              const at::Tensor& shape_dirs, const at::Tensor& posedirs, const JointBlend& joints,
              const std::vector<int64_t>& parents, const SkinningWeights& weights,
              const at::Tensor& constant_correctives = {});

// Points on the mesh by barycentric interpolation: out[b, l] = sum_k bary[l, k] * V[b, faces[face_idx[l], k]].
// vertices (B, V, 3), faces (F, 3) int64, face_idx (L) int64, bary (L, 3) -> (B, L, 3).
at::Tensor vertices_to_landmarks(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& face_idx,
                                 const at::Tensor& bary);

}  // namespace genzi::body
