#include "genzi/body/body_model.h"

#include <torch/types.h>

#include <string>

#include "genzi/body/lbs.h"
#include "genzi/body/rotations.h"
#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"

namespace genzi::body {
namespace {

void check_option(bool ok, const std::string& message, const std::string& field, const std::string& value,
                  const std::string& expected, const ModelData& data) {
  require(ok, message, {.file = data.path.string(), .field = field, .value = value, .expected = expected});
}

}  // namespace

BodyModel::BodyModel(ModelData data, BodyModelOptions options) : data_(std::move(data)), options_(options) {
  const ModelData& d = data_;
  check_option(options_.num_betas >= 0 && options_.num_betas <= d.num_shape_components,
               "the model has fewer shape components than asked for", "num_betas",
               std::to_string(options_.num_betas), "0.." + std::to_string(d.num_shape_components), d);
  check_option(options_.num_expression >= 0 && options_.num_expression <= d.num_expression_components,
               "the model has fewer expression components than asked for", "num_expression",
               std::to_string(options_.num_expression), "0.." + std::to_string(d.num_expression_components), d);
  const std::string no_hands = "the model has no hand PCA (hands_componentsl/r, hands_meanl/r)";
  check_option(!options_.use_pca || d.has_hand_pca(), no_hands, "use_pca", "true",
               "use_pca = false with 45-d axis-angle hands", d);
  check_option(options_.flat_hand_mean || d.has_hand_pca(), no_hands, "flat_hand_mean", "false",
               "flat_hand_mean = true", d);
  if (options_.use_pca)
    check_option(options_.num_pca_comps >= 1 && options_.num_pca_comps <= kHandPoseDim,
                 "invalid number of hand PCA components", "num_pca_comps", std::to_string(options_.num_pca_comps),
                 "1..45", d);

  shape_dirs_ = at::cat({d.shapedirs.narrow(2, 0, options_.num_betas),
                         d.shapedirs.narrow(2, d.expression_offset, options_.num_expression)}, 2)
                    .contiguous();
  joint_blend_ = joint_blend(d.j_regressor, d.v_template, shape_dirs_);
  skinning_ = skinning_weights(d.lbs_weights);
  if (options_.use_pca) {
    left_hand_components_ = d.hands_components_left.narrow(0, 0, options_.num_pca_comps).contiguous();
    right_hand_components_ = d.hands_components_right.narrow(0, 0, options_.num_pca_comps).contiguous();
  }
  posedirs_ = d.posedirs;
  pose_mean_ = at::zeros({kNumJoints, 3}, d.v_template.options());
  if (!options_.flat_hand_mean) {
    const int64_t left_first = 1 + kNumBodyJoints + 3;  // after global, body, jaw and eyes
    pose_mean_.narrow(0, left_first, kNumHandJoints).copy_(d.hands_mean_left.view({kNumHandJoints, 3}));
    pose_mean_.narrow(0, left_first + kNumHandJoints, kNumHandJoints).copy_(d.hands_mean_right.view({kNumHandJoints, 3}));
  }
}

BodyModel BodyModel::load(const std::filesystem::path& path, BodyModelOptions options, const LoadOptions& load) {
  return BodyModel(load_model_data(path, load), options);
}

BodyModel BodyModel::to(c10::Device device, at::ScalarType dtype) const {
  require(!has_constant_joints(), "a body model with constant joints cannot be converted; convert the full model",
          {.file = data_.path.string(), .field = "constant joints"});
  return BodyModel(data_.to(device, dtype), options_);
}

BodyModel BodyModel::with_constant_joints(int64_t first_constant, const at::Tensor& constant_rot_mats) const {
  require(!has_constant_joints(), "the body model already has constant joints",
          {.file = data_.path.string(), .field = "constant joints"});
  require(first_constant >= 1 && first_constant <= kNumJoints, "the first constant joint must be a non-root joint",
          {.field = "first_constant", .value = std::to_string(first_constant), .expected = "1..55"});
  const int64_t count = kNumJoints - first_constant;
  const bool shape_ok = constant_rot_mats.defined() && constant_rot_mats.dim() == 4 &&
                        constant_rot_mats.size(0) == 1 && constant_rot_mats.size(1) == count &&
                        constant_rot_mats.size(2) == 3 && constant_rot_mats.size(3) == 3;
  require(shape_ok, "constant joint rotations have the wrong shape",
          {.field = "constant_rot_mats", .value = constant_rot_mats.defined() ? tensor_text(constant_rot_mats) : "undefined",
           .expected = "(1, " + std::to_string(count) + ", 3, 3)"});
  BodyModel copy = *this;
  const int64_t kept_rows = 9 * (first_constant - 1);
  const at::Tensor rotations = constant_rot_mats.to(data_.v_template.options()).detach();
  const at::Tensor feature = (rotations - at::eye(3, rotations.options())).reshape({1, -1});
  copy.constant_correctives_ =
      at::matmul(feature, data_.posedirs.narrow(0, kept_rows, 9 * count)).view({data_.num_vertices(), 3});
  copy.posedirs_ = data_.posedirs.narrow(0, 0, kept_rows).contiguous();
  return copy;
}

namespace {

// One input: the given tensor checked against (batch, width) (or (1, width) when shared), or zeros.
class ParamChecker {
 public:
  ParamChecker(const ModelData& data, int64_t batch) : data_(data), batch_(batch) {}

  at::Tensor take(const at::Tensor& t, const char* name, int64_t width, bool shareable = false) const {
    const at::TensorOptions options = data_.v_template.options();
    if (!t.defined()) return at::zeros({batch_, width}, options);
    std::string expected = "(";  // built by appending: GCC 12 misreports "literal" + std::string chains
    expected += std::to_string(batch_);
    expected += ", ";
    expected += std::to_string(width);
    expected += ") ";
    expected += c10::toString(options.dtype().toScalarType());
    expected += " on " + data_.device().str();
    const bool rows_ok = t.dim() >= 1 && (t.size(0) == batch_ || (shareable && t.size(0) == 1));
    // (B, width), or (B, n, 3) with n * 3 = width (body_pose as (B, 21, 3)).
    const bool width_ok = (t.dim() == 2 && t.size(1) == width) || (t.dim() == 3 && t.size(2) == 3 && t.size(1) * 3 == width);
    const bool ok = rows_ok && width_ok && t.scalar_type() == data_.dtype() && t.device() == data_.device();
    require(ok, "body model input has the wrong shape, dtype or device",
            {.field = name, .value = tensor_text(t), .expected = expected});
    const at::Tensor flat = t.reshape({t.size(0), width});
    return flat.size(0) == batch_ ? flat : flat.expand({batch_, width});
  }

 private:
  const ModelData& data_;
  int64_t batch_;
};

int64_t batch_of(std::initializer_list<const at::Tensor*> tensors, std::initializer_list<const at::Tensor*> shareable) {
  int64_t batch = 0;
  for (const at::Tensor* t : tensors)
    if (t->defined() && t->dim() >= 1) batch = std::max(batch, t->size(0));
  for (const at::Tensor* t : shareable)
    if (t->defined() && t->dim() >= 1) batch = std::max(batch, t->size(0));
  return batch > 0 ? batch : 1;
}

}  // namespace

at::Tensor BodyModel::shape_coefficients(const at::Tensor& betas, const at::Tensor& expression, int64_t batch) const {
  const ParamChecker check(data_, batch);
  return at::cat({check.take(betas, "betas", options_.num_betas, true),
                  check.take(expression, "expression", options_.num_expression, true)}, 1);
}

at::Tensor BodyModel::full_pose(const BodyParams& p) const {
  const int64_t batch = batch_of({&p.global_orient, &p.body_pose, &p.jaw_pose, &p.leye_pose, &p.reye_pose,
                                  &p.left_hand_pose, &p.right_hand_pose, &p.transl},
                                 {&p.betas, &p.expression});
  const ParamChecker check(data_, batch);
  at::Tensor left = check.take(p.left_hand_pose, "left_hand_pose", hand_pose_dim());
  at::Tensor right = check.take(p.right_hand_pose, "right_hand_pose", hand_pose_dim());
  if (options_.use_pca) {
    left = at::einsum("bi,ij->bj", {left, left_hand_components_});
    right = at::einsum("bi,ij->bj", {right, right_hand_components_});
  }
  const at::Tensor pose = at::cat({check.take(p.global_orient, "global_orient", 3).view({batch, 1, 3}),
                                   check.take(p.body_pose, "body_pose", kNumBodyJoints * 3).view({batch, kNumBodyJoints, 3}),
                                   check.take(p.jaw_pose, "jaw_pose", 3).view({batch, 1, 3}),
                                   check.take(p.leye_pose, "leye_pose", 3).view({batch, 1, 3}),
                                   check.take(p.reye_pose, "reye_pose", 3).view({batch, 1, 3}),
                                   left.reshape({batch, kNumHandJoints, 3}), right.reshape({batch, kNumHandJoints, 3})},
                                  1);
  return pose + pose_mean_;
}

BodyOutput BodyModel::forward(const BodyParams& p) const {
  require(!has_constant_joints(), "forward() takes free face and hand poses; use forward_rotations on a model "
          "with constant joints", {.file = data_.path.string(), .field = "constant joints"});
  const at::Tensor pose = full_pose(p);
  BodyOutput out = forward_rotations(axis_angle_to_matrix(pose), p.betas, p.expression, p.transl);
  out.full_pose = pose;
  return out;
}

BodyOutput BodyModel::forward_rotations(const at::Tensor& rot_mats, const at::Tensor& betas,
                                        const at::Tensor& expression, const at::Tensor& transl) const {
  const bool rot_ok = rot_mats.defined() && rot_mats.dim() == 4 && rot_mats.size(1) == kNumJoints &&
                      rot_mats.size(2) == 3 && rot_mats.size(3) == 3 && rot_mats.scalar_type() == data_.dtype() &&
                      rot_mats.device() == data_.device();
  require(rot_ok, "body model rotations have the wrong shape, dtype or device",
          {.field = "rot_mats", .value = rot_mats.defined() ? tensor_text(rot_mats) : "undefined",
           .expected = "(B, 55, 3, 3) " + std::string(c10::toString(data_.dtype())) + " on " + data_.device().str()});
  const int64_t batch = rot_mats.size(0);
  const at::Tensor coeffs = shape_coefficients(betas, expression, batch);
  const ParamChecker check(data_, batch);
  const at::Tensor offset = check.take(transl, "transl", 3).unsqueeze(1);

  const LbsResult skinned = lbs(coeffs, rot_mats, data_.v_template, shape_dirs_, posedirs_, joint_blend_,
                                data_.parent_list, skinning_, constant_correctives_);
  const at::Tensor landmarks =
      vertices_to_landmarks(skinned.vertices, data_.faces, data_.lmk_faces_idx, data_.lmk_bary_coords);
  const at::Tensor vertex_joints = skinned.vertices.index_select(1, data_.vertex_joint_ids);

  BodyOutput out;
  out.vertices = skinned.vertices + offset;
  out.joints = at::cat({skinned.joints, vertex_joints, landmarks}, 1) + offset;
  out.rest_joints = skinned.rest_joints;
  return out;
}

at::Tensor BodyModel::rest_joints(const at::Tensor& betas, const at::Tensor& expression) const {
  const int64_t batch = batch_of({}, {&betas, &expression});
  const at::Tensor coeffs = shape_coefficients(betas, expression, batch);
  return blend_joints(joint_blend_, coeffs);
}

}  // namespace genzi::body
