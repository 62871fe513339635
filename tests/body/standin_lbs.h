#pragma once
// A plain linear-blend-skinning pose of a body model's arrays (Eigen, double), as smplx's lbs() computes
// it without pose correctives: for the stand-in's tests and its render tool, independent of the libtorch
// forward pass in body_model.h.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

namespace genzi::body::standin_test {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

inline Matrix3d rodrigues(const Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle < 1e-12) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
}

struct Posed {
  std::vector<Vector3d> vertices;
  std::vector<Vector3d> joints;
};

// rest_vertices (V), weights (V, J) row-major, rest_joints (J), parents (J, -1 first), pose (J axis-angles).
inline Posed pose_body(const std::vector<Vector3d>& rest_vertices, const Eigen::MatrixXd& weights,
                       const std::vector<Vector3d>& rest_joints, const std::vector<int>& parents,
                       const std::vector<Vector3d>& pose) {
  const std::size_t J = rest_joints.size();
  std::vector<Matrix4d> world(J), relative(J);
  Posed out;
  for (std::size_t j = 0; j < J; ++j) {
    Matrix4d local = Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = rodrigues(pose[j]);
    const int p = parents[j];
    local.topRightCorner<3, 1>() = p < 0 ? rest_joints[j] : Vector3d(rest_joints[j] - rest_joints[static_cast<std::size_t>(p)]);
    world[j] = p < 0 ? local : Matrix4d(world[static_cast<std::size_t>(p)] * local);
    relative[j] = world[j];
    relative[j].topRightCorner<3, 1>() -= world[j].topLeftCorner<3, 3>() * rest_joints[j];
    out.joints.push_back(world[j].topRightCorner<3, 1>());
  }
  out.vertices.resize(rest_vertices.size());
  for (std::size_t v = 0; v < rest_vertices.size(); ++v) {
    Matrix4d blend = Matrix4d::Zero();
    for (std::size_t j = 0; j < J; ++j) {
      const double w = weights(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(j));
      if (w != 0) blend += w * relative[j];
    }
    out.vertices[v] = blend.topLeftCorner<3, 3>() * rest_vertices[v] + blend.topRightCorner<3, 1>();
  }
  return out;
}

}  // namespace genzi::body::standin_test
