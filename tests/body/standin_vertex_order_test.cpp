// Renumbering the stand-in's mesh: every triangle keeps its corners' positions and winding, and the features go
// where they are sent.
#include "genzi/body/standin_vertex_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

// An octahedron: six vertices, eight faces wound outwards.
SurfaceMesh octahedron() {
  SurfaceMesh mesh;
  mesh.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  mesh.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return mesh;
}

TEST(StandinVertexOrder, RenumberingKeepsTheSameSurface) {
  const SurfaceMesh original = octahedron();
  const std::vector<int> from = {1, 2, 3}, to = {3, 0, 1};
  const std::vector<int> order = order_moving(from, to, 6);
  for (std::size_t k = 0; k < from.size(); ++k) EXPECT_EQ(order[std::size_t(to[k])], from[k]) << k;
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> identity(6);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(sorted, identity);

  SurfaceMesh moved = original;
  reorder_vertices(moved, order);
  ASSERT_EQ(moved.faces.size(), original.faces.size());
  for (std::size_t f = 0; f < moved.faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(moved.vertices[std::size_t(moved.faces[f][k])], original.vertices[std::size_t(original.faces[f][k])])
          << "face " << f << " corner " << k;
  const std::vector<int> parts = {10, 11, 12, 13, 14, 15};
  const std::vector<int> moved_parts = reordered(parts, order);
  for (std::size_t v = 0; v < 6; ++v) EXPECT_EQ(moved_parts[v], parts[std::size_t(order[v])]);

  EXPECT_THROW(reorder_vertices(moved, std::vector<int>(6, 0)), Error);
  EXPECT_THROW(order_moving({1, 1}, {2, 3}, 6), Error);
  EXPECT_THROW(order_moving({1}, {6}, 6), Error);
}

}  // namespace
}  // namespace genzi::body::standin
