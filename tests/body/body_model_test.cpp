#include "tensor_compare.h"
#include "genzi/body/body_model.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/types.h>

#include <functional>

#include "genzi/body/lbs.h"
#include "genzi/body/rotations.h"
#include "genzi/core/error.h"
#include "synthetic_model.h"
#include "test_errors.h"

namespace genzi::body {
namespace {
using genzi::test::max_abs;

ModelData small_model(at::ScalarType dtype = at::kDouble, bool hands = true) {
  test::SyntheticSpec spec;
  spec.hands = hands;
  return model_data_from_npz(test::synthetic_model_npz(spec), "synthetic.npz", {.dtype = dtype});
}


// A 300-vertex model: one intra-op thread, since OpenMP's per-op fork and join costs more than it saves on
// tensors this small (and far more on a busy machine: 0.9 s instead of 12-34 s for the gradient check).
class BodyModelTest : public ::testing::Test {
 protected:
  void SetUp() override { at::set_num_threads(1); }
};

BodyParams random_params(const BodyModel& model, int64_t batch, double scale, uint64_t seed) {
  at::manual_seed(seed);
  const auto o = at::TensorOptions().dtype(model.data().dtype());
  BodyParams p;
  p.betas = at::randn({batch, model.options().num_betas}, o);
  p.expression = at::randn({batch, model.options().num_expression}, o);
  p.global_orient = at::randn({batch, 3}, o);
  p.body_pose = at::randn({batch, kNumBodyJoints * 3}, o) * scale;
  p.jaw_pose = at::randn({batch, 3}, o) * scale;
  p.leye_pose = at::randn({batch, 3}, o) * scale;
  p.reye_pose = at::randn({batch, 3}, o) * scale;
  p.left_hand_pose = at::randn({batch, model.hand_pose_dim()}, o) * scale;
  p.right_hand_pose = at::randn({batch, model.hand_pose_dim()}, o) * scale;
  p.transl = at::randn({batch, 3}, o);
  return p;
}

TEST_F(BodyModelTest, RestPoseRootRotationAndTranslation) {
  const BodyModel model(small_model(), {.use_pca = false, .flat_hand_mean = true});
  const ModelData& d = model.data();
  const BodyParams random = random_params(model, 2, 0.3, 11);

  // All rotations zero: the shaped template, with joints regressed from it.
  BodyParams rest;
  rest.betas = random.betas;
  rest.expression = random.expression;
  const BodyOutput out = model.forward(rest);
  const at::Tensor coeffs = at::cat({rest.betas, rest.expression}, 1);
  const at::Tensor dirs = at::cat({d.shapedirs.narrow(2, 0, 10), d.shapedirs.narrow(2, d.expression_offset, 10)}, 2);
  const at::Tensor shaped = d.v_template + at::einsum("bl,vkl->bvk", {coeffs, dirs});
  const at::Tensor rest_joints = at::einsum("jv,bvk->bjk", {d.j_regressor, shaped});
  EXPECT_LT(max_abs(out.vertices, shaped), 1e-12);
  EXPECT_LT(max_abs(out.joints.narrow(1, 0, kNumJoints), rest_joints), 1e-12);
  EXPECT_LT(max_abs(out.rest_joints, rest_joints), 1e-12);
  EXPECT_LT(max_abs(model.rest_joints(rest.betas, rest.expression), rest_joints), 1e-12);
  EXPECT_EQ(out.joints.size(1), kNumOutputJoints);
  // Extra joints are the posed vertices smplx selects; landmarks interpolate their faces.
  EXPECT_LT(max_abs(out.joints.narrow(1, kFirstVertexJoint, kNumVertexJoints), shaped.index_select(1, d.vertex_joint_ids)), 1e-12);
  const at::Tensor face = d.faces[d.lmk_faces_idx[4].item<int64_t>()];
  const at::Tensor bary = d.lmk_bary_coords[4];
  at::Tensor landmark = at::zeros({2, 3}, at::kDouble);
  for (int k = 0; k < 3; ++k) landmark += bary[k] * shaped.select(1, face[k].item<int64_t>());
  EXPECT_LT(max_abs(out.joints.select(1, kFirstLandmark + 4), landmark), 1e-12);

  // global_orient pivots about J0(betas) and transl is added afterwards: x' = R (x - J0) + J0 + t for every
  // vertex and joint (no pose correctives come from the root).
  BodyParams turned = rest;
  turned.global_orient = random.global_orient;
  turned.transl = random.transl;
  const BodyOutput moved = model.forward(turned);
  const at::Tensor r = axis_angle_to_matrix(turned.global_orient);  // (2, 3, 3)
  const at::Tensor j0 = rest_joints.narrow(1, 0, 1);
  auto rigid = [&](const at::Tensor& x) {
    return at::matmul(x - j0, r.transpose(1, 2)) + j0 + turned.transl.unsqueeze(1);
  };
  EXPECT_LT(max_abs(moved.vertices, rigid(out.vertices)), 1e-12);
  EXPECT_LT(max_abs(moved.joints, rigid(out.joints)), 1e-12);
  EXPECT_LT(max_abs(moved.rest_joints, out.rest_joints), 1e-15);  // rest joints carry no pose or transl
}

TEST_F(BodyModelTest, HandPoseConventions) {
  const ModelData d = small_model();
  at::manual_seed(2);
  const at::Tensor coeffs = at::randn({3, 6}, at::kDouble);
  const at::Tensor left_aa = at::matmul(coeffs, d.hands_components_left.narrow(0, 0, 6));
  const at::Tensor right_aa = at::matmul(coeffs, d.hands_components_right.narrow(0, 0, 6));
  BodyParams pca;
  pca.left_hand_pose = coeffs;
  pca.right_hand_pose = coeffs;
  auto hands = [](const at::Tensor& pose, int64_t first) { return pose.narrow(1, first, kNumHandJoints).reshape({-1, 45}); };

  const BodyModel relaxed(d, {.use_pca = true, .num_pca_comps = 6, .flat_hand_mean = false});
  const at::Tensor relaxed_pose = relaxed.full_pose(pca);
  EXPECT_LT(max_abs(hands(relaxed_pose, 25), left_aa + d.hands_mean_left), 1e-12);
  EXPECT_LT(max_abs(hands(relaxed_pose, 40), right_aa + d.hands_mean_right), 1e-12);
  EXPECT_EQ(relaxed_pose.narrow(1, 0, 25).abs().max().item<double>(), 0.0);  // the mean touches only the hands

  const BodyModel flat(d, {.use_pca = true, .num_pca_comps = 6, .flat_hand_mean = true});
  EXPECT_LT(max_abs(hands(flat.full_pose(pca), 25), left_aa), 1e-12);

  // Full axis-angle over the mean equals PCA with the same rotations, and a flat model fed the sum agrees:
  // the exported-file convention (export.h).
  const BodyModel full(d, {.use_pca = false, .flat_hand_mean = false});
  BodyParams direct;
  direct.left_hand_pose = left_aa;
  direct.right_hand_pose = right_aa;
  EXPECT_LT(max_abs(full.forward(direct).vertices, relaxed.forward(pca).vertices), 1e-12);
  const BodyModel full_flat(d, {.use_pca = false, .flat_hand_mean = true});
  BodyParams absolute;
  absolute.left_hand_pose = hands(relaxed_pose, 25);
  absolute.right_hand_pose = hands(relaxed_pose, 40);
  EXPECT_LT(max_abs(full_flat.forward(absolute).vertices, relaxed.forward(pca).vertices), 1e-12);
}

TEST_F(BodyModelTest, BatchingRotationInputAndShapeSharing) {
  const BodyModel model(small_model(), {.use_pca = true, .num_pca_comps = 12});
  const BodyParams p = random_params(model, 3, 0.5, 21);
  const BodyOutput batched = model.forward(p);
  ASSERT_EQ(batched.vertices.sizes(), (at::IntArrayRef{3, 300, 3}));
  ASSERT_EQ(batched.joints.sizes(), (at::IntArrayRef{3, 127, 3}));
  ASSERT_EQ(batched.full_pose.sizes(), (at::IntArrayRef{3, 55, 3}));
  for (int64_t b = 0; b < 3; ++b) {
    BodyParams one;
    for (auto field : {&BodyParams::betas, &BodyParams::expression, &BodyParams::global_orient, &BodyParams::body_pose,
                       &BodyParams::jaw_pose, &BodyParams::leye_pose, &BodyParams::reye_pose, &BodyParams::left_hand_pose,
                       &BodyParams::right_hand_pose, &BodyParams::transl})
      one.*field = (p.*field).narrow(0, b, 1);
    const BodyOutput single = model.forward(one);
    EXPECT_LT(max_abs(single.vertices[0], batched.vertices[b]), 1e-12);
    EXPECT_LT(max_abs(single.joints[0], batched.joints[b]), 1e-12);
  }
  // The rotation-matrix entry point gives the same bodies.
  const BodyOutput from_matrices =
      model.forward_rotations(axis_angle_to_matrix(batched.full_pose), p.betas, p.expression, p.transl);
  EXPECT_LT(max_abs(from_matrices.vertices, batched.vertices), 1e-12);
  EXPECT_FALSE(from_matrices.full_pose.defined());
  // body_pose as (B, 21, 3); one shape shared by the batch.
  BodyParams shared = p;
  shared.body_pose = p.body_pose.view({3, 21, 3});
  shared.betas = p.betas.narrow(0, 0, 1);
  shared.expression = p.expression.narrow(0, 0, 1);
  BodyParams repeated = p;
  repeated.betas = p.betas.narrow(0, 0, 1).expand({3, -1});
  repeated.expression = p.expression.narrow(0, 0, 1).expand({3, -1});
  EXPECT_LT(max_abs(model.forward(shared).vertices, model.forward(repeated).vertices), 1e-12);
  // float32 and float64 agree to float32 rounding.
  const BodyModel model32 = model.to(c10::Device(c10::kCPU), at::kFloat);
  BodyParams p32;
  for (auto field : {&BodyParams::betas, &BodyParams::expression, &BodyParams::global_orient, &BodyParams::body_pose,
                     &BodyParams::jaw_pose, &BodyParams::leye_pose, &BodyParams::reye_pose, &BodyParams::left_hand_pose,
                     &BodyParams::right_hand_pose, &BodyParams::transl})
    p32.*field = (p.*field).to(at::kFloat);
  EXPECT_LT(max_abs(model32.forward(p32).vertices.to(at::kDouble), batched.vertices), 1e-5);
}

TEST_F(BodyModelTest, GradientsMatchFiniteDifferences) {
  const BodyModel model(small_model(), {.use_pca = true, .num_pca_comps = 6, .flat_hand_mean = false});
  BodyParams p = random_params(model, 2, 0.4, 31);
  p.body_pose.narrow(1, 0, 3).zero_();  // an optimiser's zero start goes through the Rodrigues epsilon
  at::manual_seed(32);
  const at::Tensor vertex_weights = at::randn({2, 300, 3}, at::kDouble);
  const at::Tensor joint_weights = at::randn({2, 127, 3}, at::kDouble);
  auto loss = [&](const BodyParams& q) {
    const BodyOutput out = model.forward(q);
    return (out.vertices * vertex_weights).sum() + (out.joints * joint_weights).sum();
  };
  std::vector<std::pair<const char*, at::Tensor BodyParams::*>> fields = {
      {"betas", &BodyParams::betas}, {"expression", &BodyParams::expression}, {"global_orient", &BodyParams::global_orient},
      {"body_pose", &BodyParams::body_pose}, {"jaw_pose", &BodyParams::jaw_pose}, {"leye_pose", &BodyParams::leye_pose},
      {"reye_pose", &BodyParams::reye_pose}, {"left_hand_pose", &BodyParams::left_hand_pose}, {"right_hand_pose", &BodyParams::right_hand_pose},
      {"transl", &BodyParams::transl}};
  BodyParams leaf = p;
  for (auto& [name, field] : fields) leaf.*field = (p.*field).clone().requires_grad_(true);
  loss(leaf).backward();

  const double eps = 1e-6;
  for (auto& [name, field] : fields) {
    const at::Tensor analytic = (leaf.*field).grad();
    ASSERT_TRUE(analytic.defined()) << name;
    const at::Tensor base = p.*field;
    // Up to 12 entries per input, spread over it (every entry of the short ones).
    const int64_t stride = std::max<int64_t>(1, base.numel() / 12);
    for (int64_t i = 0; i < base.numel(); i += stride) {
      BodyParams plus = p, minus = p;
      plus.*field = base.clone();
      minus.*field = base.clone();
      (plus.*field).view({-1})[i] += eps;
      (minus.*field).view({-1})[i] -= eps;
      const double numeric = (loss(plus).item<double>() - loss(minus).item<double>()) / (2 * eps);
      const double g = analytic.view({-1})[i].item<double>();
      EXPECT_NEAR(g, numeric, 1e-6 + 1e-6 * std::abs(numeric)) << name << "[" << i << "]";
    }
  }
}

TEST_F(BodyModelTest, RejectsBadOptionsAndInputs) {
  const ModelData d = small_model();
  EXPECT_THROW(BodyModel(d, {.num_betas = 11}), Error);  // the v1.0-style file has 10
  EXPECT_THROW(BodyModel(d, {.num_expression = 11}), Error);
  EXPECT_THROW(BodyModel(d, {.num_pca_comps = 46}), Error);
  EXPECT_THROW(BodyModel(small_model(at::kDouble, false)), Error);  // PCA hands without PCA
  EXPECT_NO_THROW(BodyModel(small_model(at::kDouble, false), {.use_pca = false, .flat_hand_mean = true}));

  const BodyModel model(d, {.use_pca = true, .num_pca_comps = 12});
  auto message = [&](const BodyParams& p) {
    try {
      model.forward(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  BodyParams p;
  p.body_pose = at::zeros({2, 60}, at::kDouble);
  EXPECT_NE(message(p).find("'body_pose'"), std::string::npos) << message(p);
  EXPECT_NE(message(p).find("(2, 63)"), std::string::npos) << message(p);
  p.body_pose = at::zeros({2, 63}, at::kFloat);
  EXPECT_NE(message(p).find("Float"), std::string::npos) << message(p);
  p.body_pose = at::zeros({2, 63}, at::kDouble);
  p.left_hand_pose = at::zeros({2, 45}, at::kDouble);  // full pose given to a PCA model
  EXPECT_NE(message(p).find("'left_hand_pose'"), std::string::npos) << message(p);
  p.left_hand_pose = at::zeros({3, 12}, at::kDouble);  // batch disagrees
  EXPECT_NE(message(p).find("'body_pose'"), std::string::npos) << message(p);
  EXPECT_THROW(model.forward_rotations(at::zeros({2, 54, 3, 3}, at::kDouble)), Error);
}

// The fit's model: joints 22..54 held at constant rotations, their correctives computed once. Same vertices and
// joints as the full model given the same rotations; forward() and to() are refused on it.
TEST_F(BodyModelTest, ConstantJointsGiveTheFullModelsOutput) {
  const BodyModel model(small_model());
  const BodyParams p = random_params(model, 2, 0.4, 11);
  const at::Tensor rotations = axis_angle_to_matrix(model.full_pose(p));
  const at::Tensor tail = rotations.slice(1, 22).slice(0, 0, 1);
  const at::Tensor shared = at::cat({rotations.slice(1, 0, 22), tail.expand({2, -1, -1, -1})}, 1);
  const BodyModel constant = model.with_constant_joints(22, tail);
  EXPECT_TRUE(constant.has_constant_joints());
  const BodyOutput full = model.forward_rotations(shared, p.betas, p.expression, p.transl);
  const BodyOutput fast = constant.forward_rotations(shared, p.betas, p.expression, p.transl);
  EXPECT_LT(max_abs(full.vertices, fast.vertices), 1e-12);
  EXPECT_LT(max_abs(full.joints, fast.joints), 1e-12);
  test::expect_error([&] { constant.forward(p); }, {"forward_rotations"});
  test::expect_error([&] { constant.to(at::kCPU, at::kFloat); }, {"constant joints"});
  test::expect_error([&] { model.with_constant_joints(0, tail); }, {"first_constant"});
  test::expect_error([&] { model.with_constant_joints(23, tail); }, {"constant_rot_mats"});
}

}  // namespace
}  // namespace genzi::body
