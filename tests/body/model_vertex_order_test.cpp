// Renumbering a body model's vertices: the posed surface is the same surface, and the extra joints and landmarks
// follow their vertices.
#include "genzi/body/model_vertex_order.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include <algorithm>
#include <numeric>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"

namespace genzi::body {
namespace {

const NpzArchive& standin_archive() {
  static const NpzArchive archive = make_standin_model();
  return archive;
}

BodyParams bent_params() {
  BodyParams p;
  p.betas = torch::linspace(-1, 1, 10).reshape({1, 10});
  p.body_pose = torch::zeros({1, 63});
  p.body_pose[0][3 * 3 + 0] = 1.2;   // left knee
  p.body_pose[0][3 * 17 + 1] = -1.4;  // left elbow
  return p;
}

TEST(ModelVertexOrder, RenumberingPosesTheSameSurface) {
  const std::int64_t V = standin_archive().at("v_template").shape[0];
  // Reverse the first 300 ids and move five features to new places.
  std::vector<std::int64_t> order(static_cast<std::size_t>(V));
  std::iota(order.begin(), order.end(), 0);
  std::reverse(order.begin(), order.begin() + 300);
  const NpzArchive reversed = reorder_vertices(standin_archive(), order);
  const std::vector<std::int64_t> from = {1, 2, 3, 4, 5}, to = {5, 100, 1, 7000, 2};
  const std::vector<std::int64_t> moving = order_moving(from, to, V);
  for (std::size_t k = 0; k < from.size(); ++k) EXPECT_EQ(moving[std::size_t(to[k])], from[k]) << k;
  const NpzArchive moved = reorder_vertices(reversed, moving);

  const BodyModel original(model_data_from_npz(standin_archive(), "standin"));
  const BodyModel renumbered(model_data_from_npz(moved, "renumbered"));
  torch::NoGradGuard no_grad;
  const BodyOutput a = original.forward(bent_params());
  const BodyOutput b = renumbered.forward(bent_params());
  // new id v holds old vertex order[moving[v]].
  std::vector<std::int64_t> old_of_new(static_cast<std::size_t>(V));
  for (std::int64_t v = 0; v < V; ++v) old_of_new[std::size_t(v)] = order[std::size_t(moving[std::size_t(v)])];
  const at::Tensor index = torch::tensor(old_of_new, torch::kLong);
  EXPECT_TRUE(torch::allclose(b.vertices[0], a.vertices[0].index_select(0, index), 0, 1e-6));
  EXPECT_TRUE(torch::allclose(b.joints, a.joints, 0, 1e-6));  // extra joints and landmarks follow their vertices

  EXPECT_THROW(reorder_vertices(standin_archive(), std::vector<std::int64_t>(std::size_t(V), 0)), Error);
  EXPECT_THROW(order_moving({1, 1}, {2, 3}, V), Error);
  EXPECT_THROW(order_moving({1}, {V}, V), Error);
}

}  // namespace
}  // namespace genzi::body
