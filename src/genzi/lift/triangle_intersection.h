#pragma once
// The exact narrow phase of body self-collision (reference-spec §6.5 item 7): the 17-axis separating-axis
// triangle–triangle test and the shared-vertex rule, in double precision, free of torch.
#include <Eigen/Core>
#include <array>
#include <optional>

namespace genzi::lift {

using Triangle = std::array<Eigen::Vector3d, 3>;

// The axis families of the test, in the order they are tried.
enum class SeparatingAxis {
  normal_a,           // the face normal of a
  normal_b,           // the face normal of b
  edge_cross,         // one of the 9 crosses of an edge of a with an edge of b
  in_plane_edge_normal,  // normal x edge, 3 per triangle: the separating lines of coplanar triangles
};

// The first family with an axis on which the two triangles' projections are disjoint, or nullopt when
// they intersect. Touching projections (equal bounds) do not separate, so touching triangles intersect.
// Degenerate axes (parallel edges, degenerate triangles) project to a point and never separate.
std::optional<SeparatingAxis> find_separating_axis(const Triangle& a, const Triangle& b);

inline bool triangles_intersect(const Triangle& a, const Triangle& b) { return !find_separating_axis(a, b); }

// Whether a corner of a equals a corner of b exactly (all three coordinates): mesh neighbours touch there and
// are no collision.
bool triangles_share_vertex(const Triangle& a, const Triangle& b);

}  // namespace genzi::lift
