#include "genzi/scene/ray_index.h"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/scene/closest_point_triangle.h"
#include "test_shapes.h"

namespace genzi::scene {
namespace {

using Eigen::Vector3f;

TEST(RayIndex, QuadHitsMissesAndOcclusion) {
  const TriangleMesh quad = test::make_quad(1.f);
  const RayIndex index(quad);

  const Hit hit = index.intersect({.origin = {0.3f, 0.2f, 2.f}, .direction = {0.f, 0.f, -1.f}});
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.geometry, 0u);
  EXPECT_NEAR(hit.t, 2.f, 1e-6f);
  // The normal follows the winding: counter-clockwise seen from +z.
  EXPECT_GT(hit.normal.normalized().z(), 0.999f);
  // The barycentrics reproduce the hit point on the face that was hit.
  const auto& face = quad.faces[hit.face];
  const Vector3f from_uv = (1 - hit.u - hit.v) * quad.positions[face[0]] + hit.u * quad.positions[face[1]] +
                           hit.v * quad.positions[face[2]];
  EXPECT_LT((from_uv - Vector3f(0.3f, 0.2f, 0.f)).norm(), 1e-5f);

  // t is measured in units of |direction|.
  EXPECT_NEAR(index.intersect({.origin = {0.f, 0.f, 2.f}, .direction = {0.f, 0.f, -4.f}}).t, 0.5f, 1e-6f);
  // Back faces are hit too (scenes are double-sided).
  const Hit from_below = index.intersect({.origin = {0.f, 0.5f, -1.f}, .direction = {0.f, 0.f, 1.f}});
  ASSERT_TRUE(from_below.hit());
  EXPECT_NEAR(from_below.t, 1.f, 1e-6f);

  EXPECT_FALSE(index.intersect({.origin = {1.5f, 0.f, 2.f}, .direction = {0.f, 0.f, -1.f}}).hit());
  EXPECT_FALSE(index.intersect({.origin = {0.f, 0.f, 2.f}, .direction = {0.f, 0.f, 1.f}}).hit());
  // tfar and tnear bound the segment.
  EXPECT_FALSE(index.intersect({.origin = {0.f, 0.f, 2.f}, .direction = {0.f, 0.f, -1.f}, .tfar = 1.9f}).hit());
  EXPECT_FALSE(index.intersect({.origin = {0.f, 0.f, 2.f}, .direction = {0.f, 0.f, -1.f}, .tnear = 2.1f}).hit());

  EXPECT_TRUE(index.occluded({.origin = {0.f, 0.f, 2.f}, .direction = {0.f, 0.f, -1.f}}));
  EXPECT_FALSE(index.occluded({.origin = {0.f, 0.f, 2.f}, .direction = {0.f, 0.f, -1.f}, .tfar = 1.5f}));
  EXPECT_FALSE(index.occluded({.origin = {3.f, 0.f, 2.f}, .direction = {0.f, 0.f, -1.f}}));
}

TEST(RayIndex, CubeClosestPointsMatchBruteForce) {
  const TriangleMesh cube = test::make_box({-1.f, -1.f, -1.f}, {1.f, 1.f, 1.f});
  const RayIndex index(cube);

  // Inside: the nearest face.
  ClosestPoint inside = index.closest_point({0.2f, 0.7f, -0.1f}, 10.f);
  ASSERT_TRUE(inside.found());
  EXPECT_NEAR(inside.distance, 0.3f, 1e-6f);
  EXPECT_LT((inside.point - Vector3f(0.2f, 1.f, -0.1f)).norm(), 1e-6f);
  // Outside a corner: the corner itself.
  ClosestPoint corner = index.closest_point({2.f, 2.f, 2.f}, 10.f);
  ASSERT_TRUE(corner.found());
  EXPECT_NEAR(corner.distance, std::sqrt(3.f), 1e-5f);
  EXPECT_LT((corner.point - Vector3f(1.f, 1.f, 1.f)).norm(), 1e-6f);
  // Outside an edge.
  EXPECT_NEAR(index.closest_point({2.f, 0.5f, 2.f}, 10.f).distance, std::sqrt(2.f), 1e-5f);
  // Truncation: nothing within the radius.
  EXPECT_FALSE(index.closest_point({2.f, 2.f, 2.f}, 1.7f).found());
  EXPECT_TRUE(index.closest_point({2.f, 2.f, 2.f}, 1.8f).found());

  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coordinate(-3.f, 3.f);
  for (int i = 0; i < 300; ++i) {
    const Vector3f p(coordinate(rng), coordinate(rng), coordinate(rng));
    float best = std::numeric_limits<float>::infinity();
    for (const auto& f : cube.faces) {
      const Vector3f q = closest_point_on_triangle(p, cube.positions[f[0]], cube.positions[f[1]], cube.positions[f[2]]);
      best = std::min(best, (q - p).norm());
    }
    // The analytic box distance as a second, independent reference.
    const Vector3f outside = (p.cwiseAbs() - Vector3f::Ones()).cwiseMax(0.f);
    const float analytic = outside.squaredNorm() > 0 ? outside.norm() : (Vector3f::Ones() - p.cwiseAbs()).minCoeff();
    const ClosestPoint found = index.closest_point(p, std::numeric_limits<float>::infinity());
    ASSERT_TRUE(found.found());
    EXPECT_NEAR(found.distance, best, 1e-5f);
    EXPECT_NEAR(found.distance, analytic, 1e-5f);
    EXPECT_NEAR((found.point - p).norm(), found.distance, 1e-5f);
  }
}

TEST(RayIndex, BatchedQueriesEqualSingleOnesAcrossGeometries) {
  const TriangleMesh cube = test::make_box({-1.f, -1.f, -1.f}, {1.f, 1.f, 1.f});
  const TriangleMesh empty;
  const TriangleMesh floor = test::make_quad(5.f, -2.f);
  const std::array<const TriangleMesh*, 3> meshes{&cube, &empty, &floor};
  const RayIndex index(meshes);
  EXPECT_EQ(&index.mesh(2), &floor);

  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coordinate(-4.f, 4.f);
  std::vector<Ray> rays(1001);  // not a multiple of the packet size
  for (auto& ray : rays) {
    ray.origin = Vector3f(coordinate(rng), coordinate(rng), coordinate(rng));
    ray.direction = Vector3f(coordinate(rng), coordinate(rng), coordinate(rng));
    ray.tfar = std::uniform_real_distribution<float>(0.5f, 10.f)(rng);
  }
  std::vector<Hit> hits(rays.size());
  std::vector<std::uint8_t> occluded(rays.size());
  index.intersect(rays, hits);
  index.occluded(rays, occluded);
  int cube_hits = 0, floor_hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit single = index.intersect(rays[i]);
    ASSERT_EQ(hits[i].hit(), single.hit()) << i;
    EXPECT_EQ(occluded[i] != 0, single.hit()) << i;
    EXPECT_EQ(index.occluded(rays[i]), single.hit()) << i;
    if (!single.hit()) continue;
    EXPECT_EQ(hits[i].geometry, single.geometry);
    EXPECT_EQ(hits[i].face, single.face);
    EXPECT_FLOAT_EQ(hits[i].t, single.t);
    EXPECT_NE(single.geometry, 1u);  // the empty mesh has nothing to hit
    (single.geometry == 0 ? cube_hits : floor_hits)++;
  }
  EXPECT_GT(cube_hits, 50);
  EXPECT_GT(floor_hits, 50);

  const ClosestPoint on_floor = index.closest_point({4.f, 4.f, -1.5f}, 1.f);
  ASSERT_TRUE(on_floor.found());
  EXPECT_EQ(on_floor.geometry, 2u);
  EXPECT_NEAR(on_floor.distance, 0.5f, 1e-6f);
}

TEST(RayIndex, AllHitsReportsEveryCrossingCoincidentOnesIncluded) {
  // A box standing on a floor: its underside and the floor's quad lie in one plane, in two geometries.
  const TriangleMesh box = test::make_box({-0.5f, -0.5f, 0.f}, {0.5f, 0.5f, 1.f});
  const TriangleMesh floor = test::make_quad(3.f);
  const std::array<const TriangleMesh*, 2> meshes{&box, &floor};
  const RayIndex index(meshes);
  std::vector<Ray> rays(3);
  rays[0] = Ray{.origin = {0.1f, 0.2f, 2.f}, .direction = {0.f, 0.f, -1.f}, .tnear = 0.f, .tfar = 3.f};
  rays[1] = Ray{.origin = {2.f, 0.2f, 0.5f}, .direction = {-1.f, 0.f, 0.f}, .tnear = 0.f, .tfar = 1.8f};  // stops inside
  rays[2] = Ray{.origin = {2.f, 2.f, 2.f}, .direction = {0.f, 1.f, 0.f}, .tnear = 0.f, .tfar = 5.f};     // misses
  const std::vector<std::vector<Hit>> hits = index.all_hits(rays);
  ASSERT_EQ(hits.size(), 3u);
  ASSERT_EQ(hits[0].size(), 3u);  // the box's top, then its underside and the floor, both at t = 2
  EXPECT_FLOAT_EQ(hits[0][0].t, 1.f);
  EXPECT_EQ(hits[0][0].geometry, 0u);
  EXPECT_GT(hits[0][0].normal.z(), 0.f);
  EXPECT_FLOAT_EQ(hits[0][1].t, 2.f);
  EXPECT_FLOAT_EQ(hits[0][2].t, 2.f);
  EXPECT_NE(hits[0][1].geometry, hits[0][2].geometry);
  ASSERT_EQ(hits[1].size(), 1u);
  EXPECT_FLOAT_EQ(hits[1][0].t, 1.5f);
  EXPECT_TRUE(hits[2].empty());
  // The first of them is what intersect() finds.
  const Hit first = index.intersect(rays[0]);
  EXPECT_EQ(first.face, hits[0][0].face);
  EXPECT_FLOAT_EQ(first.t, hits[0][0].t);
}

TEST(RayIndex, BadInputIsAnError) {
  TriangleMesh broken = test::make_quad(1.f);
  broken.faces.push_back({0, 1, 9});
  EXPECT_THROW(RayIndex{broken}, Error);

  const TriangleMesh quad = test::make_quad(1.f);
  RayIndex index(quad);
  std::vector<Ray> rays(3, Ray{.origin = {0, 0, 1}, .direction = {0, 0, -1}});
  std::vector<Hit> hits(2);
  EXPECT_THROW(index.intersect(rays, hits), Error);
  EXPECT_THROW(index.mesh(1), Error);
  EXPECT_THROW(index.closest_point({0, 0, 0}, -1.f), Error);

  // Moving keeps the index usable.
  RayIndex moved = std::move(index);
  EXPECT_TRUE(moved.intersect(rays[0]).hit());
}

}  // namespace
}  // namespace genzi::scene
