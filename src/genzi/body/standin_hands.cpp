#include "genzi/body/standin_hands.h"

#include <Eigen/Geometry>
#include <vector>

#include "genzi/body/standin_skeleton.h"
#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

using Eigen::Vector3d;
using Vector45 = Eigen::Matrix<double, 45, 1>;

// The palm faces -y in the rest pose; a digit curls about digit direction x palm normal.
Vector3d flexion_axis(int digit) {
  return left_hand_layout()[static_cast<std::size_t>(digit)].direction.cross(Vector3d(0, -1, 0)).normalized();
}
// Spreading turns a finger about the palm normal, away from the middle finger.
Vector3d spread_axis() { return Vector3d(0, -1, 0); }

void set(Vector45& v, int digit, int segment, const Vector3d& axis_angle) {
  v.segment<3>(3 * (3 * digit + segment)) = axis_angle;
}

Vector45 curl(const std::vector<int>& digits, std::array<double, 3> per_segment) {
  Vector45 v = Vector45::Zero();
  for (const int d : digits)
    for (int s = 0; s < 3; ++s) set(v, d, s, per_segment[static_cast<std::size_t>(s)] * flexion_axis(d));
  return v;
}

// The left hand's leading directions (unnormalised).
std::vector<Vector45> leading_directions() {
  std::vector<Vector45> out;
  const std::vector<int> fingers = {kIndex, kMiddle, kRing, kPinky};
  out.push_back(curl({kIndex, kMiddle, kPinky, kRing, kThumb}, {1.0, 1.0, 0.8}));
  Vector45 spread = Vector45::Zero();
  set(spread, kIndex, 0, 0.25 * spread_axis());  // about -y: the index turns towards +z, away from the others
  set(spread, kMiddle, 0, 0.05 * spread_axis());
  set(spread, kRing, 0, -0.15 * spread_axis());
  set(spread, kPinky, 0, -0.3 * spread_axis());
  out.push_back(spread);
  Vector45 oppose = Vector45::Zero();  // the thumb swings under the palm towards the little finger
  set(oppose, kThumb, 0, 0.8 * Vector3d(1, 0, 0) + 0.4 * flexion_axis(kThumb));
  set(oppose, kThumb, 1, 0.5 * flexion_axis(kThumb));
  out.push_back(oppose);
  out.push_back(curl({kMiddle, kPinky, kRing, kThumb}, {1.2, 1.2, 0.9}));
  out.push_back(curl(fingers, {0.0, 1.0, 0.8}));
  out.push_back(curl({kPinky, kRing}, {1.0, 1.0, 0.8}));
  return out;
}

Eigen::Matrix<double, 45, 45> orthonormal_basis(const std::vector<Vector45>& leading) {
  Eigen::Matrix<double, 45, 45> rows;
  int n = 0;
  auto add = [&](Vector45 v) {
    for (int k = 0; k < n; ++k) v -= rows.row(k).transpose().dot(v) * rows.row(k).transpose();
    for (int k = 0; k < n; ++k) v -= rows.row(k).transpose().dot(v) * rows.row(k).transpose();  // twice: stable
    if (v.norm() < 1e-6 || n == 45) return;
    rows.row(n++) = v.normalized().transpose();
  };
  for (const Vector45& v : leading) add(v);
  for (int i = 0; i < 45; ++i) add(Vector45::Unit(i));
  require(n == 45, "stand-in hand basis is incomplete");
  return rows;
}

Vector45 mirror(const Vector45& v) {
  Vector45 m = v;
  for (int j = 0; j < 15; ++j) {
    m[3 * j + 1] = -v[3 * j + 1];
    m[3 * j + 2] = -v[3 * j + 2];
  }
  return m;
}

}  // namespace

HandPoseSpace hand_pose_space(bool left) {
  HandPoseSpace space;
  space.components = orthonormal_basis(leading_directions());
  space.mean = Vector45::Zero();
  const std::array<std::pair<int, double>, 4> relaxed = {{{kIndex, 0.15}, {kMiddle, 0.2}, {kRing, 0.25}, {kPinky, 0.3}}};
  for (const auto& [digit, amount] : relaxed)
    for (int s = 0; s < 3; ++s) set(space.mean, digit, s, amount * (s == 2 ? 0.7 : 1.0) * flexion_axis(digit));
  set(space.mean, kThumb, 0, 0.15 * Vector3d(1, 0, 0));
  set(space.mean, kThumb, 1, 0.15 * flexion_axis(kThumb));
  set(space.mean, kThumb, 2, 0.1 * flexion_axis(kThumb));
  if (!left) {
    for (int r = 0; r < 45; ++r) space.components.row(r) = mirror(space.components.row(r).transpose()).transpose();
    space.mean = mirror(space.mean);
  }
  return space;
}

}  // namespace genzi::body::standin
