// The local surface patch (scene/local_patch.h) is the input of the view ranking, so its tests live here.
#include "genzi/scene/local_patch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "genzi/scene/ray_index.h"
#include "procedural_scene.h"

namespace genzi::scene {
namespace {

bool cell_contains(const PatchCell& cell, const Eigen::Vector3f& q) {
  const Eigen::Vector3f a = cell.corners[0], b = cell.corners[1], c = cell.corners[2];
  const Eigen::Vector3f n = (b - a).cross(c - a);
  const float tol = -1e-4f * n.squaredNorm();
  return (b - a).cross(q - a).dot(n) >= tol && (c - b).cross(q - b).dot(n) >= tol && (a - c).cross(q - c).dot(n) >= tol;
}

TEST(LocalPatch, BigFacesAreSubdividedAroundThePointAndHitsMapToTheirCells) {
  SceneBuilder b;
  const int m = b.material({0.5f, 0.5f, 0.5f});
  b.quad({-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}, m);  // two triangles, 14 m diagonal
  const Scene scene = b.build("floor");
  const Eigen::Vector3f p(0.3f, 0.2f, 0.f);
  PatchOptions options;
  options.radius = 0.15f;
  options.max_edge = 0.0375f;
  const auto patch = find_local_patch(scene.mesh, p, options);
  ASSERT_TRUE(patch.has_value());
  EXPECT_GT(patch->normal().dot(Eigen::Vector3f::UnitZ()), 0.9999f);
  EXPECT_LT((patch->nearest_vertex() - p).norm(), options.max_edge);

  // Every cell has a corner within the radius, and the cells cover the disc up to a cell's size.
  for (const PatchCell& cell : patch->cells()) {
    float nearest = 1e9f;
    for (const auto& c : cell.corners) nearest = std::min(nearest, (c - p).norm());
    EXPECT_LE(nearest, options.radius + 1e-6f);
    EXPECT_LE((cell.corners[1] - cell.corners[0]).norm(), options.max_edge);
  }
  const double r = options.radius, d = options.max_edge;
  EXPECT_GT(patch->area(), std::numbers::pi * (r - d) * (r - d));
  EXPECT_LT(patch->area(), std::numbers::pi * (r + d) * (r + d));

  // A ray hit on the floor maps back to the cell that contains it; hits well inside the disc always do.
  const RayIndex index(scene.mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> offset(-0.2f, 0.2f);
  int inner_hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3f q = p + Eigen::Vector3f(offset(rng), offset(rng), 0.f);
    const Hit hit = index.intersect({q + Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, -1)});
    ASSERT_TRUE(hit.hit());
    const int cell = patch->find(hit.face, hit.u, hit.v);
    if (cell >= 0) {
      EXPECT_TRUE(cell_contains(patch->cells()[cell], q)) << q.transpose();
    }
    if ((q - p).norm() < r - 1.5 * d) {
      ++inner_hits;
      EXPECT_GE(cell, 0) << q.transpose();
    }
  }
  EXPECT_GT(inner_hits, 50);
}

TEST(LocalPatch, OnAFineMeshItIsTheReferenceRule) {
  // A floor grid of 2.5 cm squares: nothing is subdivided, so the patch is exactly the faces with a vertex
  // within the radius (one connected piece).
  SceneBuilder b;
  const int m = b.material({0.5f, 0.5f, 0.5f});
  constexpr int cells = 24;
  constexpr float step = 0.025f;
  // Shared corners must have bit-identical coordinates, as in a real mesh file.
  auto at = [&](int i) { return -0.3f + float(i) * step; };
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      b.quad({at(i), at(j), 0}, {at(i + 1), at(j), 0}, {at(i + 1), at(j + 1), 0}, {at(i), at(j + 1), 0}, m);
    }
  }
  const Scene scene = b.build("grid");
  const Eigen::Vector3f p(0.01f, -0.02f, 0.005f);
  PatchOptions options;
  options.max_edge = 0.0375f;
  const auto patch = find_local_patch(scene.mesh, p, options);
  ASSERT_TRUE(patch.has_value());
  std::set<std::uint32_t> expected, got;
  for (std::uint32_t f = 0; f < scene.mesh.faces.size(); ++f) {
    for (std::uint32_t v : scene.mesh.faces[f]) {
      if ((scene.mesh.positions[v] - p).norm() <= options.radius) expected.insert(f);
    }
  }
  for (const PatchCell& cell : patch->cells()) {
    EXPECT_EQ(cell.level, 0);
    got.insert(cell.face);
  }
  EXPECT_EQ(got, expected);
}

TEST(LocalPatch, TheNearestConnectedPieceWinsAndFarPointsHaveNone) {
  SceneBuilder b;
  const int m = b.material({0.5f, 0.5f, 0.5f});
  b.quad({-0.5f, -0.5f, 0.f}, {0.5f, -0.5f, 0.f}, {0.5f, 0.5f, 0.f}, {-0.5f, 0.5f, 0.f}, m);
  b.quad({-0.5f, -0.5f, 0.1f}, {0.5f, -0.5f, 0.1f}, {0.5f, 0.5f, 0.1f}, {-0.5f, 0.5f, 0.1f}, m);
  const Scene scene = b.build("two plates");
  for (const auto& [height, plate] : {std::pair{0.03f, 0.f}, std::pair{0.07f, 0.1f}}) {
    const auto patch = find_local_patch(scene.mesh, {0.f, 0.f, height});
    ASSERT_TRUE(patch.has_value());
    for (const PatchCell& cell : patch->cells()) {
      for (const auto& c : cell.corners) EXPECT_FLOAT_EQ(c.z(), plate);
    }
  }
  EXPECT_FALSE(find_local_patch(scene.mesh, {0.f, 0.f, 1.f}).has_value());
}

TEST(LocalPatch, FacesOfDifferentSubdivisionLevelsStayConnected) {
  // Two faces share the short edge x = 0: a small one to the left (split twice) and a 3 m sliver to the right
  // (split seven times). Their cells meet along the shared edge at different spacings but form one piece.
  SceneBuilder both;
  const int mb = both.material({0.5f, 0.5f, 0.5f});
  // Left face: (0,-0.05) (0,0.05) (-0.1,0); right face: (0,0.05) (0,-0.05) (3,0). Same edge, opposite order.
  both.triangle({0.f, -0.05f, 0.f}, {0.f, 0.05f, 0.f}, {-0.1f, 0.f, 0.f}, mb);
  both.triangle({0.f, 0.05f, 0.f}, {0.f, -0.05f, 0.f}, {3.f, 0.f, 0.f}, mb);
  const Scene scene = both.build("two levels");
  PatchOptions options;
  options.max_edge = 0.0375f;
  const auto patch = find_local_patch(scene.mesh, {0.f, 0.f, 0.01f}, options);
  ASSERT_TRUE(patch.has_value());
  std::set<std::uint32_t> faces;
  std::set<int> levels;
  for (const PatchCell& cell : patch->cells()) {
    faces.insert(cell.face);
    levels.insert(cell.level);
  }
  EXPECT_TRUE(faces.count(0) && faces.count(1)) << "the patch must span both faces";
  EXPECT_EQ(levels.size(), 2u);
}

TEST(LocalPatch, FileNormalsGiveThePatchNormal) {
  SceneBuilder b;
  const int m = b.material({0.5f, 0.5f, 0.5f});
  b.quad({-0.5f, -0.5f, 0.f}, {0.5f, -0.5f, 0.f}, {0.5f, 0.5f, 0.f}, {-0.5f, 0.5f, 0.f}, m);
  Scene scene = b.build("plate");
  const Eigen::Vector3f tilted = Eigen::Vector3f(0.f, 0.6f, 0.8f);
  scene.mesh.normals.assign(scene.mesh.positions.size(), tilted);
  const auto patch = find_local_patch(scene.mesh, {0.1f, 0.1f, 0.f});
  ASSERT_TRUE(patch.has_value());
  EXPECT_GT(patch->normal().dot(tilted), 0.9999f);
}

}  // namespace
}  // namespace genzi::scene
