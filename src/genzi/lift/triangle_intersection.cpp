// Separating axes: if two convex polyhedra (here flat triangles) are disjoint, some axis among the face normals
// and the edge-edge crosses separates their projections; for coplanar triangles the crosses all vanish and the
// in-plane edge normals take their place.
#include "genzi/lift/triangle_intersection.h"

#include <Eigen/Geometry>
#include <algorithm>

namespace genzi::lift {
namespace {

struct Interval {
  double low, high;
};

Interval project(const Triangle& t, const Eigen::Vector3d& axis) {
  const double p0 = axis.dot(t[0]), p1 = axis.dot(t[1]), p2 = axis.dot(t[2]);
  return {std::min({p0, p1, p2}), std::max({p0, p1, p2})};
}

bool separates(const Triangle& a, const Triangle& b, const Eigen::Vector3d& axis) {
  const Interval pa = project(a, axis), pb = project(b, axis);
  return pa.high < pb.low || pb.high < pa.low;
}

std::array<Eigen::Vector3d, 3> edges(const Triangle& t) { return {t[1] - t[0], t[2] - t[1], t[0] - t[2]}; }

}  // namespace

std::optional<SeparatingAxis> find_separating_axis(const Triangle& a, const Triangle& b) {
  const auto edges_a = edges(a), edges_b = edges(b);
  const Eigen::Vector3d normal_a = edges_a[0].cross(edges_a[1]);
  const Eigen::Vector3d normal_b = edges_b[0].cross(edges_b[1]);
  if (separates(a, b, normal_a)) return SeparatingAxis::normal_a;
  if (separates(a, b, normal_b)) return SeparatingAxis::normal_b;
  for (const auto& ea : edges_a) {
    for (const auto& eb : edges_b) {
      if (separates(a, b, ea.cross(eb))) return SeparatingAxis::edge_cross;
    }
  }
  for (int e = 0; e < 3; ++e) {
    if (separates(a, b, normal_a.cross(edges_a[e])) || separates(a, b, normal_b.cross(edges_b[e]))) {
      return SeparatingAxis::in_plane_edge_normal;
    }
  }
  return std::nullopt;
}

bool triangles_share_vertex(const Triangle& a, const Triangle& b) {
  for (const auto& p : a) {
    for (const auto& q : b) {
      if (p == q) return true;
    }
  }
  return false;
}

}  // namespace genzi::lift
