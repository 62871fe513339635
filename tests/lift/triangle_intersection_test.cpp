// The separating-axis test: the verdict for hand-built cases (one per axis family), agreement with an
// independent edge-through-triangle oracle on random pairs, and the shared-vertex rule.
#include "genzi/lift/triangle_intersection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace genzi::lift {
namespace {

using Eigen::Vector3d;

const Triangle kFlat = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};  // z = 0, normal +z

Triangle shifted(const Triangle& t, const Vector3d& by) { return {t[0] + by, t[1] + by, t[2] + by}; }

TEST(TriangleIntersection, CrossingTrianglesIntersect) {
  const Triangle piercing = {Vector3d(0.25, 0.1, -0.5), Vector3d(0.25, 0.1, 0.5), Vector3d(0.25, 0.6, 0)};
  EXPECT_TRUE(triangles_intersect(kFlat, piercing));
  EXPECT_TRUE(triangles_intersect(piercing, kFlat));
}

TEST(TriangleIntersection, FaceNormalOfFirstSeparates) {
  const Triangle above = shifted(kFlat, Vector3d(0.1, 0.1, 0.2));
  EXPECT_EQ(find_separating_axis(kFlat, above), SeparatingAxis::normal_a);
}

TEST(TriangleIntersection, FaceNormalOfSecondSeparates) {
  // Vertical in x = 0.3 and wholly above the flat triangle: its own normal (x) sees overlap, the flat one's does not.
  const Triangle upright = {Vector3d(0.3, 0, 0.1), Vector3d(0.3, 1, 0.1), Vector3d(0.3, 0.5, 1)};
  EXPECT_EQ(find_separating_axis(upright, kFlat), SeparatingAxis::normal_b);
}

TEST(TriangleIntersection, EdgeCrossSeparatesSkewEdges) {
  // An edge along x at z = 0 (its triangle hangs below) and one along y at z = eps (its triangle rises):
  // neither face normal separates them, x cross y = z does.
  const double eps = 1e-3;
  const Triangle hanging = {Vector3d(-1, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, -1)};
  const Triangle rising = {Vector3d(0, -1, eps), Vector3d(0, 1, eps), Vector3d(1, 0, 1)};
  EXPECT_EQ(find_separating_axis(hanging, rising), SeparatingAxis::edge_cross);
}

TEST(TriangleIntersection, CoplanarCasesUseInPlaneEdgeNormals) {
  const Triangle beyond_hypotenuse = {Vector3d(0.6, 0.6, 0), Vector3d(1.5, 0.6, 0), Vector3d(0.6, 1.5, 0)};
  EXPECT_EQ(find_separating_axis(kFlat, beyond_hypotenuse), SeparatingAxis::in_plane_edge_normal);
  const Triangle overlapping = {Vector3d(0.2, 0.2, 0), Vector3d(0.9, 0.05, 0), Vector3d(0.1, 0.9, 0)};
  EXPECT_TRUE(triangles_intersect(kFlat, overlapping));
}

TEST(TriangleIntersection, ParallelPlanesNearMissAndFarApart) {
  EXPECT_EQ(find_separating_axis(kFlat, shifted(kFlat, Vector3d(0, 0, 1e-7))), SeparatingAxis::normal_a);
  EXPECT_FALSE(triangles_intersect(kFlat, shifted(kFlat, Vector3d(5, -3, 2))));
}

TEST(TriangleIntersection, TouchingCountsAsIntersecting) {
  // A vertex resting exactly on the other's interior: no axis separates, the shared-vertex rule does not apply.
  const Triangle resting = {Vector3d(0.2, 0.2, 0), Vector3d(0.2, 0.3, 1), Vector3d(0.3, 0.2, 1)};
  EXPECT_TRUE(triangles_intersect(kFlat, resting));
  EXPECT_FALSE(triangles_share_vertex(kFlat, resting));
}

TEST(TriangleIntersection, SharedVertexIsExactCoordinateEquality) {
  const Triangle neighbour = {Vector3d(1, 0, 0), Vector3d(1, 1, 0), Vector3d(0.5, 0.5, 1)};
  EXPECT_TRUE(triangles_share_vertex(kFlat, neighbour));
  const Triangle almost = {Vector3d(1 + 1e-12, 0, 0), Vector3d(1, 1, 0), Vector3d(0.5, 0.5, 1)};
  EXPECT_FALSE(triangles_share_vertex(kFlat, almost));
}

// Independent oracle for triangles in general position: they intersect iff an edge of one passes through the other.
bool segment_crosses_triangle(const Vector3d& p, const Vector3d& q, const Triangle& t) {
  const Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
  const double dp = n.dot(p - t[0]), dq = n.dot(q - t[0]);
  if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0)) return false;
  const Vector3d x = p + dp / (dp - dq) * (q - p);
  for (int k = 0; k < 3; ++k) {
    if (n.dot((t[(k + 1) % 3] - t[k]).cross(x - t[k])) < 0) return false;
  }
  return true;
}

bool oracle_intersect(const Triangle& a, const Triangle& b) {
  for (int k = 0; k < 3; ++k) {
    if (segment_crosses_triangle(a[k], a[(k + 1) % 3], b) || segment_crosses_triangle(b[k], b[(k + 1) % 3], a)) {
      return true;
    }
  }
  return false;
}

TEST(TriangleIntersection, AgreesWithEdgeThroughTriangleOracle) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  auto random_triangle = [&] { return Triangle{Vector3d(u(rng), u(rng), u(rng)), Vector3d(u(rng), u(rng), u(rng)),
                                               Vector3d(u(rng), u(rng), u(rng))}; };
  int intersecting = 0;
  for (int i = 0; i < 4000; ++i) {
    const Triangle a = random_triangle(), b = random_triangle();
    const bool expected = oracle_intersect(a, b);
    intersecting += expected;
    ASSERT_EQ(triangles_intersect(a, b), expected) << "pair " << i;
  }
  EXPECT_GT(intersecting, 200);  // both verdicts are well represented
  EXPECT_LT(intersecting, 3800);
}

}  // namespace
}  // namespace genzi::lift
