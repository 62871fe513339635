#include "genzi/body/priors.h"

#include <torch/types.h>

#include <string>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"

namespace genzi::body {
namespace {

using Rule = AnglePriorEntry::Rule;

// (..., 21, 3) or (..., 63) -> (..., 63).
at::Tensor flat_body_pose(const at::Tensor& body_pose, const char* what) {
  const bool ok = body_pose.defined() && body_pose.is_floating_point() && body_pose.dim() >= 1 &&
                  (body_pose.size(-1) == 63 || (body_pose.dim() >= 2 && body_pose.size(-1) == 3 && body_pose.size(-2) == 21));
  require(ok, std::string(what) + ": wrong body pose shape",
          {.value = body_pose.defined() ? shape_text(body_pose) : "undefined", .expected = "(..., 21, 3) or (..., 63) floating point"});
  if (body_pose.size(-1) == 63) return body_pose;
  auto shape = body_pose.sizes().vec();
  shape.resize(shape.size() - 2);
  shape.push_back(63);
  return body_pose.reshape(shape);
}

void require_trailing(const at::Tensor& t, const char* what, const char* expected, int64_t size = -1) {
  const bool ok = t.defined() && t.is_floating_point() && t.dim() >= 1 && (size < 0 || t.size(-1) == size);
  require(ok, std::string(what) + ": wrong input shape", {.value = t.defined() ? shape_text(t) : "undefined", .expected = expected});
}

// Columns of the flat pose that the entries with `rule` read, and their count.
at::Tensor columns(Rule rule, const at::Tensor& like) {
  std::vector<int64_t> cols;
  for (const auto& e : kAnglePriorEntries) {
    if (e.rule == rule) cols.push_back((e.joint - 1) * 3 + e.axis);
  }
  return at::tensor(cols, at::TensorOptions().dtype(at::kLong)).to(like.device());
}

}  // namespace

const std::array<AnglePriorEntry, kNumAnglePriorEntries> kAnglePriorEntries = {{
    {1, 0, Rule::positive},   // left_hip x
    {2, 0, Rule::positive},   // right_hip x
    {3, 0, Rule::negative},   // spine1 x
    {4, 0, Rule::negative},   // left_knee x
    {5, 0, Rule::negative},   // right_knee x
    {6, 0, Rule::negative},   // spine2 x
    {7, 0, Rule::negative},   // left_ankle x
    {8, 0, Rule::negative},   // right_ankle x
    {9, 0, Rule::negative},   // spine3 x
    {12, 0, Rule::negative},  // neck x
    {13, 1, Rule::positive},  // left_collar y
    {14, 1, Rule::negative},  // right_collar y
    {16, 1, Rule::positive},  // left_shoulder y
    {17, 1, Rule::negative},  // right_shoulder y
    {18, 1, Rule::positive},  // left_elbow y
    {19, 1, Rule::negative},  // right_elbow y
    {10, 0, Rule::magnitude}, {10, 1, Rule::magnitude}, {10, 2, Rule::magnitude},  // left_foot
    {11, 0, Rule::magnitude}, {11, 1, Rule::magnitude}, {11, 2, Rule::magnitude},  // right_foot
    {15, 0, Rule::magnitude}, {15, 1, Rule::magnitude}, {15, 2, Rule::magnitude},  // head
    {20, 1, Rule::magnitude},  // left_wrist y
    {21, 1, Rule::magnitude},  // right_wrist y
}};

at::Tensor angle_prior(const at::Tensor& body_pose) {
  const at::Tensor pose = flat_body_pose(body_pose, "angle_prior");
  const at::Tensor positive = at::relu(pose.index_select(-1, columns(Rule::positive, pose))).sum(-1);
  const at::Tensor negative = at::relu(-pose.index_select(-1, columns(Rule::negative, pose))).sum(-1);
  const at::Tensor magnitude = pose.index_select(-1, columns(Rule::magnitude, pose)).abs().sum(-1);
  return (positive + negative + magnitude) / static_cast<double>(kNumAnglePriorEntries);
}

at::Tensor vposer_latent_prior(const at::Tensor& z) {
  require_trailing(z, "vposer_latent_prior", "(..., 32) floating point", 32);
  return z.square().mean(-1);
}

at::Tensor axis_angle_pose_prior(const at::Tensor& body_pose) {
  return flat_body_pose(body_pose, "axis_angle_pose_prior").square().mean(-1);
}

at::Tensor betas_prior(const at::Tensor& betas, double beta0_weight) {
  require_trailing(betas, "betas_prior", "(..., n) floating point, n >= 1");
  at::Tensor m = at::ones({betas.size(-1)}, betas.options());
  m[0] = beta0_weight;
  return (m * betas).square().mean(-1);
}

}  // namespace genzi::body
