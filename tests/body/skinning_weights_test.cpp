#include "genzi/body/skinning_weights.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/autograd.h>

#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"
#include "gradient_check.h"
#include "tensor_compare.h"

namespace genzi::body {
namespace {
using genzi::test::max_abs;

// Row-stochastic (V, J) weights with `per_row` joints per vertex, as a body model's.
at::Tensor sparse_weights(int64_t vertices, int64_t joints, int64_t per_row, at::ScalarType dtype, uint64_t seed) {
  at::manual_seed(seed);
  const auto o = at::TensorOptions().dtype(dtype);
  at::Tensor w = at::zeros({vertices, joints}, o);
  const at::Tensor picks = at::rand({vertices, joints}, o).argsort(/*dim=*/int64_t{1}, /*descending=*/false).narrow(1, 0, per_row);
  w.scatter_(1, picks, at::rand({vertices, per_row}, o) + 0.1);
  return w / w.sum(1, true);
}

struct Skinned {
  at::Tensor posed, grad_transforms, grad_rest;
};

Skinned evaluate(const SkinningWeights& weights, const at::Tensor& transforms_values, const at::Tensor& rest_values,
                 const at::Tensor& upstream, SkinningEvaluation evaluation) {
  const at::Tensor transforms = transforms_values.clone().requires_grad_(true);
  const at::Tensor rest = rest_values.clone().requires_grad_(true);
  const at::Tensor posed = skin_vertices(weights, transforms, rest, evaluation);
  (posed * upstream).sum().backward();
  return {posed.detach(), transforms.grad(), rest.grad()};
}

TEST(SkinningWeights, ListsTheNonZeroEntriesOfSparseWeightsOnly) {
  const at::Tensor w = sparse_weights(50, 55, 4, at::kDouble, 1);
  const SkinningWeights sparse = skinning_weights(w);
  ASSERT_TRUE(sparse.sparse());
  EXPECT_EQ(sparse.offsets.size(0), 51);
  EXPECT_EQ(sparse.values.size(0), 200);
  EXPECT_EQ(sparse.offsets[50].item<int64_t>(), 200);
  // Each listed entry is the matrix's own value at its row and joint.
  for (int64_t v : {0, 17, 49})
    for (int64_t e = sparse.offsets[v].item<int64_t>(); e < sparse.offsets[v + 1].item<int64_t>(); ++e)
      EXPECT_EQ(sparse.values[e].item<double>(), w[v][sparse.joints[e].item<int64_t>()].item<double>());
  EXPECT_FALSE(skinning_weights(at::rand({50, 55}, at::kDouble) + 0.1).sparse()) << "dense weights stay dense";
}

TEST(SkinningWeights, TheStandInBodyTakesTheSparsePath) {
  const ModelData data = model_data_from_npz(make_standin_model(), "standin", {});
  EXPECT_TRUE(skinning_weights(data.lbs_weights).sparse());
}

TEST(SkinningWeights, TheSparseNodeMatchesTheTensorOpsValuesAndGradients) {
  for (const at::ScalarType dtype : {at::kDouble, at::kFloat}) {
    const double tolerance = dtype == at::kDouble ? 1e-12 : 2e-5;
    const SkinningWeights weights = skinning_weights(sparse_weights(300, 55, 4, dtype, 2));
    ASSERT_TRUE(weights.sparse());
    const at::Tensor transforms = at::randn({2, 55, 3, 4}, at::TensorOptions().dtype(dtype));
    const at::Tensor rest = at::randn({2, 300, 3}, transforms.options());
    const at::Tensor upstream = at::randn({2, 300, 3}, transforms.options());
    const Skinned node = evaluate(weights, transforms, rest, upstream, SkinningEvaluation::automatic);
    const Skinned ops = evaluate(weights, transforms, rest, upstream, SkinningEvaluation::tensor_ops);
    EXPECT_LT(max_abs(node.posed, ops.posed), tolerance);
    EXPECT_LT(max_abs(node.grad_transforms, ops.grad_transforms), tolerance * 10);
    EXPECT_LT(max_abs(node.grad_rest, ops.grad_rest), tolerance);
    // A vertex bound to one joint moves rigidly with it.
    at::Tensor one = at::zeros({1, 55}, transforms.options());
    one[0][7] = 1;
    const at::Tensor moved = skin_vertices(skinning_weights(one), transforms.narrow(0, 0, 1), rest.narrow(0, 0, 1).narrow(1, 0, 1));
    const at::Tensor a = transforms[0][7];
    const at::Tensor expected = at::matmul(a.narrow(1, 0, 3), rest[0][0]) + a.select(1, 3);
    EXPECT_LT(max_abs(moved.view({3}), expected), tolerance);
  }
}

TEST(SkinningWeights, TheSparseNodeGradientsMatchFiniteDifferences) {
  const SkinningWeights weights = skinning_weights(sparse_weights(40, 55, 3, at::kDouble, 3));
  ASSERT_TRUE(weights.sparse());
  const at::Tensor transforms = at::randn({1, 55, 3, 4}, at::kDouble);
  const at::Tensor rest = at::randn({1, 40, 3}, at::kDouble);
  const at::Tensor upstream = at::randn({1, 40, 3}, at::kDouble);
  EXPECT_LT(genzi::test::gradient_error(
                [&](const at::Tensor& x) { return (skin_vertices(weights, x, rest) * upstream).sum(); }, transforms),
            1e-7);
  EXPECT_LT(genzi::test::gradient_error(
                [&](const at::Tensor& x) { return (skin_vertices(weights, transforms, x) * upstream).sum(); }, rest),
            1e-7);
}

TEST(SkinningWeights, MismatchedInputsAreRefusedWithTheirShapes) {
  const SkinningWeights weights = skinning_weights(sparse_weights(10, 55, 2, at::kDouble, 4));
  const auto o = at::TensorOptions().dtype(at::kDouble);
  EXPECT_THROW(skin_vertices(weights, at::zeros({1, 54, 3, 4}, o), at::zeros({1, 10, 3}, o)), Error);
  EXPECT_THROW(skin_vertices(weights, at::zeros({1, 55, 3, 4}, o), at::zeros({1, 11, 3}, o)), Error);
  EXPECT_THROW(skin_vertices(weights, at::zeros({1, 55, 3, 4}, o), at::zeros({2, 10, 3}, o)), Error);
  EXPECT_THROW(skin_vertices(weights, at::zeros({1, 55, 3, 4}), at::zeros({1, 10, 3})), Error) << "float32 inputs";
  EXPECT_THROW(skinning_weights(at::zeros({10})), Error);
}

}  // namespace
}  // namespace genzi::body
