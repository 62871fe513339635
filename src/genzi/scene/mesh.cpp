#include "genzi/scene/mesh.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <limits>

namespace genzi::scene {

AxisBox bounds(const TriangleMesh& mesh) {
  // The box of the vertices the faces use: files often carry unused vertices (points, stray helpers)
  // that are no part of the surface. Without faces, the box of all vertices.
  constexpr double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(inf), hi = Eigen::Vector3d::Constant(-inf);
  auto grow = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3d q = p.cast<double>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  };
  if (mesh.faces.empty()) {
    for (const auto& p : mesh.positions) grow(p);
  } else {
    for (const auto& f : mesh.faces)
      for (std::uint32_t v : f) grow(mesh.positions[v]);
  }
  if (!(lo.array() <= hi.array()).all()) return {};
  return {lo, hi};
}

Eigen::Vector3d Normalization::to_world(const Eigen::Vector3d& file_point) const {
  return (file_to_world * file_point.homogeneous()).head<3>();
}

Eigen::Vector3d Normalization::to_file(const Eigen::Vector3d& world_point) const {
  // file_to_world is a similarity (rotation times uniform scale), so the general inverse is exact enough
  // and keeps this correct if a caller ever sets another affine map.
  return (file_to_world.inverse() * world_point.homogeneous()).head<3>();
}

}  // namespace genzi::scene
