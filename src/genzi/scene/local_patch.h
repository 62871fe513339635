#pragma once
// The local surface patch around an interaction point p (reference spec 2.1): the connected piece of surface
// nearest to p among the triangles with a vertex within `radius` of p, plus the surface normal there.
//
// The reference computes it on a separately subdivided copy of the scene mesh, so that points on big faces
// (floors, table tops) still have vertices nearby. genzi has no such file; instead every face that touches the
// ball around p is split uniformly (midpoint subdivision, 4^level cells) until its edges are at most
// `max_edge` long, and the patch is made of those cells. Faces already small enough are used as they are, so on
// a fine mesh this is exactly the reference's rule. Cells are addressed by (face, barycentric lattice cell), so
// a ray hit on the scene mesh maps to its cell without a second ray index.
//
// Two details differ from trimesh and are deliberate: faces are adjacent when they share an edge by POSITION
// (vertices welded by exact coordinates), so the result does not depend on how the importer split vertices at
// UV or normal seams; across faces of different subdivision levels, cells are adjacent when their pieces of the
// shared face edge overlap. Zero-area faces are ignored.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "genzi/scene/mesh.h"

namespace genzi::scene {

// One cell of the uniform subdivision of mesh face `face` at `level` (n = 2^level splits per edge). With
// barycentric coordinates (a, b) in units of 1/n along vertices 1 and 2 of the face, an upright cell (i, j) has
// corners (i, j), (i+1, j), (i, j+1) and an inverted one (i+1, j), (i, j+1), (i+1, j+1).
struct PatchCell {
  std::uint32_t face = 0;
  std::uint8_t level = 0;
  bool upright = true;
  std::uint32_t i = 0, j = 0;
  std::array<Eigen::Vector3f, 3> corners;  // world
  Eigen::Vector3f normal{0.f, 0.f, 0.f};   // unit, from the face's winding
  double area = 0.0;                       // m^2
  Eigen::Vector3f centroid() const { return (corners[0] + corners[1] + corners[2]) / 3.f; }
};

struct PatchOptions {
  float radius = 0.15f;    // m: vertices within this distance of p are candidates
  float max_edge = 0.04f;  // m: faces touching the ball are subdivided until their edges are at most this long
  int max_level = 12;      // subdivision cap, at most 14 (each level is pruned to the ball, so this stays cheap)
};

class LocalPatch {
 public:
  LocalPatch(Eigen::Vector3f point, std::vector<PatchCell> cells, Eigen::Vector3f normal, Eigen::Vector3f nearest_vertex);

  const Eigen::Vector3f& point() const { return point_; }
  const std::vector<PatchCell>& cells() const { return cells_; }
  double area() const { return area_; }
  // The patch normal n_p: the vertex normal at the (subdivided) vertex nearest to p (unit).
  const Eigen::Vector3f& normal() const { return normal_; }
  const Eigen::Vector3f& nearest_vertex() const { return nearest_vertex_; }
  Eigen::AlignedBox3f bounds() const;

  // The patch cell that contains the point with barycentrics (u, v) of vertices 1 and 2 on mesh face `face`
  // (a RayIndex hit), or -1 when that point is not on the patch.
  int find(std::uint32_t face, float u, float v) const;

 private:
  Eigen::Vector3f point_;
  std::vector<PatchCell> cells_;
  Eigen::Vector3f normal_;
  Eigen::Vector3f nearest_vertex_;
  double area_ = 0.0;
  std::unordered_map<std::uint32_t, std::uint8_t> face_levels_;
  std::unordered_map<std::uint64_t, int> cell_index_;  // key: face, lattice cell and orientation
};

// The patch around p, or nullopt when no connected piece with more than one cell has a vertex within the radius.
std::optional<LocalPatch> find_local_patch(const TriangleMesh& mesh, const Eigen::Vector3f& p,
                                           const PatchOptions& options = {});

}  // namespace genzi::scene
