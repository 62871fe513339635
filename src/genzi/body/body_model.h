#pragma once
// The SMPL-X body model: smplx's SMPLX.forward (0.1.28) in libtorch. Batched, differentiable in every
// parameter, on the device and in the dtype (float32 | float64) of its ModelData.
//
// Semantics, as smplx: the 55 rotations are [global_orient | body_pose (21) | jaw | leye | reye |
// left hand (15) | right hand (15)]; hand poses are PCA coefficients times the first num_pca_comps
// components (use_pca) or 45-d axis-angle, and the hand mean is added unless flat_hand_mean.
// global_orient rotates about the shaped rest pelvis J0(betas, expression), not the origin, and transl is
// added to vertices and joints afterwards. Re-framing a body by a rigid (R, t) therefore needs
// global_orient' = R * global_orient and transl' = R (J0 + transl) + t - J0 (J0 from rest_joints()).
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <filesystem>

#include "genzi/body/lbs.h"
#include "genzi/body/model_data.h"

namespace genzi::body {

// smplx.create's options that shape the forward pass (its defaults).
struct BodyModelOptions {
  int64_t num_betas = 10;       // <= ModelData::num_shape_components
  int64_t num_expression = 10;  // <= ModelData::num_expression_components
  bool use_pca = true;          // hand poses are PCA coefficients
  int64_t num_pca_comps = 6;    // GenZI uses 12 (reference-spec §6.1)
  bool flat_hand_mean = false;  // false: a zero hand pose is the relaxed mean hand
};

// Inputs, each (B, width); an undefined tensor means zeros. betas and expression may also be (1, width)
// and are then shared by the whole batch. body_pose may be (B, 21, 3). All in the model's dtype and device.
struct BodyParams {
  at::Tensor betas;            // (B, num_betas)
  at::Tensor expression;       // (B, num_expression)
  at::Tensor global_orient;    // (B, 3) axis-angle
  at::Tensor body_pose;        // (B, 63) axis-angle of joints 1..21
  at::Tensor jaw_pose;         // (B, 3)
  at::Tensor leye_pose;        // (B, 3)
  at::Tensor reye_pose;        // (B, 3)
  at::Tensor left_hand_pose;   // (B, num_pca_comps) with use_pca, else (B, 45)
  at::Tensor right_hand_pose;  // (B, num_pca_comps) with use_pca, else (B, 45)
  at::Tensor transl;           // (B, 3)
};

struct BodyOutput {
  at::Tensor vertices;     // (B, V, 3), transl included
  at::Tensor joints;       // (B, 127, 3): 55 kinematic, 21 vertex joints, 51 landmarks (vertex_joints.h)
  at::Tensor rest_joints;  // (B, 55, 3): J(betas, expression) of the rest pose, without transl
  at::Tensor full_pose;    // (B, 55, 3) axis-angle incl. hand means; undefined after forward_rotations
};

class BodyModel {
 public:
  // Throws genzi::Error when the options ask for more than the model has (components, hand PCA).
  explicit BodyModel(ModelData data, BodyModelOptions options = {});
  static BodyModel load(const std::filesystem::path& path, BodyModelOptions options = {}, const LoadOptions& load = {});

  const ModelData& data() const { return data_; }
  const BodyModelOptions& options() const { return options_; }
  int64_t hand_pose_dim() const { return options_.use_pca ? options_.num_pca_comps : kHandPoseDim; }
  at::Tensor faces() const { return data_.faces; }

  BodyOutput forward(const BodyParams& params) const;

  // The 55 axis-angle rotations smplx assembles (PCA expanded, hand mean added): (B, 55, 3).
  at::Tensor full_pose(const BodyParams& params) const;

  // The same skinning from rotation matrices (B, 55, 3, 3), global orientation first, e.g. straight from
  // 6D or VPoser outputs; betas / expression / transl as in BodyParams (undefined = zeros).
  BodyOutput forward_rotations(const at::Tensor& rot_mats, const at::Tensor& betas = {},
                               const at::Tensor& expression = {}, const at::Tensor& transl = {}) const;

  // J(betas, expression) of the rest pose: (B, 55, 3). Row 0 is the pivot of global_orient.
  at::Tensor rest_joints(const at::Tensor& betas = {}, const at::Tensor& expression = {}) const;

  BodyModel to(c10::Device device, at::ScalarType dtype) const;

  // A copy for fits that never change joints first_constant..54 (22: the jaw, the eyes and the mean hands):
  // their pose correctives at constant_rot_mats (1, 55 - first_constant, 3, 3) are computed once, and each
  // forward_rotations multiplies only the corrective rows of joints 1..first_constant-1 (189 of 486 for 22),
  // the bulk of a pass's memory traffic. The rotations given to forward_rotations must carry those same
  // rotations for the constant joints (they still drive the skinning). forward() and to() are refused on it:
  // their poses are free. Throws genzi::Error for a first_constant outside 1..55 or a mis-shaped tensor.
  BodyModel with_constant_joints(int64_t first_constant, const at::Tensor& constant_rot_mats) const;
  bool has_constant_joints() const { return constant_correctives_.defined(); }

 private:
  at::Tensor shape_coefficients(const at::Tensor& betas, const at::Tensor& expression, int64_t batch) const;

  ModelData data_;
  BodyModelOptions options_;
  at::Tensor shape_dirs_;             // (V, 3, num_betas + num_expression): body then expression columns
  JointBlend joint_blend_;            // the regressor applied to the template and to shape_dirs_
  SkinningWeights skinning_;          // data_.lbs_weights, with their non-zero entries listed on the CPU
  at::Tensor left_hand_components_;   // (num_pca_comps, 45) when use_pca
  at::Tensor right_hand_components_;
  at::Tensor pose_mean_;              // (55, 3): zero except the hand means unless flat_hand_mean
  at::Tensor posedirs_;               // the model's posedirs, or the rows of the non-constant joints only
  at::Tensor constant_correctives_;   // (V, 3) correctives of the constant joints; undefined without them
};

}  // namespace genzi::body
