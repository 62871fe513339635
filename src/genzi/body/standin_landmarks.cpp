#include "genzi/body/standin_landmarks.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "genzi/body/standin_shape.h"
#include "genzi/body/standin_skeleton.h"
#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Closest point on triangle abc to p, as barycentric weights.
Vector3d closest_barycentric(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const Vector3d q = p - n.dot(p - a) / n2 * n;  // in the plane
    const double wa = (c - b).cross(q - b).dot(n) / n2, wb = (a - c).cross(q - c).dot(n) / n2;
    const double wc = 1.0 - wa - wb;
    if (wa >= 0 && wb >= 0 && wc >= 0) return {wa, wb, wc};
  }
  // Otherwise on an edge: the nearest of the three segment projections.
  Vector3d best(1, 0, 0);
  double best_d = std::numeric_limits<double>::infinity();
  const std::array<std::pair<int, int>, 3> edges = {{{0, 1}, {1, 2}, {2, 0}}};
  const std::array<const Vector3d*, 3> corner = {&a, &b, &c};
  for (const auto& [i, j] : edges) {
    const Vector3d& u = *corner[static_cast<std::size_t>(i)];
    const Vector3d& v = *corner[static_cast<std::size_t>(j)];
    const double len2 = (v - u).squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - u).dot(v - u) / len2, 0.0, 1.0) : 0.0;
    const double d = (u + t * (v - u) - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = Vector3d::Zero();
      best[i] = 1 - t;
      best[j] = t;
    }
  }
  return best;
}

// The vertex maximising score among those with a part in `parts` (ties: lower id).
int extreme_vertex(const SurfaceMesh& mesh, const std::vector<int>& vertex_parts, std::initializer_list<int> parts,
                   const std::function<double(const Vector3d&)>& score, const char* what) {
  int best = -1;
  double best_score = -std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (std::find(parts.begin(), parts.end(), vertex_parts[v]) == parts.end()) continue;
    const double s = score(mesh.vertices[v]);
    if (s > best_score) {
      best_score = s;
      best = static_cast<int>(v);
    }
  }
  require(best >= 0 && std::isfinite(best_score), std::string("stand-in: no vertex for the ") + what);
  return best;
}

}  // namespace

Vector3d face_point(const BodyShape& shape, double x, double y) {
  double outside = 0.25, inside = outside;
  while (shape.value({x, y, inside}) > 0) {
    outside = inside;
    inside -= 0.001;
    require(inside > -0.2, "stand-in: no face surface along -z", {.value = std::to_string(x) + ", " + std::to_string(y)});
  }
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (inside + outside);
    (shape.value({x, y, mid}) > 0 ? outside : inside) = mid;
  }
  return {x, y, 0.5 * (inside + outside)};
}

const std::array<Vector2d, kLandmarks>& landmark_layout() {
  static const std::array<Vector2d, kLandmarks> layout = {{
      // right eyebrow, outer to inner, then the left one inner to outer
      {-0.055, 0.343}, {-0.045, 0.350}, {-0.034, 0.352}, {-0.023, 0.351}, {-0.012, 0.348},
      {0.012, 0.348}, {0.023, 0.351}, {0.034, 0.352}, {0.045, 0.350}, {0.055, 0.343},
      // nose bridge, top to tip; nostrils right to left
      {0.0, 0.325}, {0.0, 0.312}, {0.0, 0.299}, {0.0, 0.288},
      {-0.014, 0.277}, {-0.007, 0.274}, {0.0, 0.273}, {0.007, 0.274}, {0.014, 0.277},
      // right eye: outer corner, upper lid, inner corner, lower lid
      {-0.046, 0.325}, {-0.037, 0.330}, {-0.026, 0.330}, {-0.018, 0.325}, {-0.026, 0.320}, {-0.037, 0.320},
      // left eye: inner corner, upper lid, outer corner, lower lid
      {0.018, 0.325}, {0.026, 0.330}, {0.037, 0.330}, {0.046, 0.325}, {0.037, 0.320}, {0.026, 0.320},
      // outer lips: right corner, upper lip to the left corner, lower lip back
      {-0.024, 0.248}, {-0.016, 0.253}, {-0.007, 0.256}, {0.0, 0.255}, {0.007, 0.256}, {0.016, 0.253},
      {0.024, 0.248}, {0.016, 0.241}, {0.007, 0.238}, {0.0, 0.237}, {-0.007, 0.238}, {-0.016, 0.241},
      // inner lips: right corner, upper, left corner, lower
      {-0.019, 0.248}, {-0.007, 0.250}, {0.0, 0.250}, {0.007, 0.250}, {0.019, 0.248},
      {0.007, 0.246}, {0.0, 0.246}, {-0.007, 0.246},
  }};
  return layout;
}

FaceLandmarks face_landmarks(const BodyShape& shape, const SurfaceMesh& mesh, const std::vector<int>& parts) {
  FaceLandmarks out;
  auto on_face = [&](int v) { return parts[static_cast<std::size_t>(v)] == kHead || parts[static_cast<std::size_t>(v)] == kJaw; };
  for (int l = 0; l < kLandmarks; ++l) {
    const Vector2d& xy = landmark_layout()[static_cast<std::size_t>(l)];
    const Vector3d target = face_point(shape, xy.x(), xy.y());
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const auto& t = mesh.faces[f];
      if (!on_face(t[0]) || !on_face(t[1]) || !on_face(t[2])) continue;
      const Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
      const Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
      const Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
      const Vector3d w = closest_barycentric(target, a, b, c);
      const double d = (w[0] * a + w[1] * b + w[2] * c - target).squaredNorm();
      if (d < best) {
        best = d;
        out.face[static_cast<std::size_t>(l)] = static_cast<int>(f);
        out.bary[static_cast<std::size_t>(l)] = w;
      }
    }
    require(std::isfinite(best), "stand-in: no face triangle for a landmark");
  }
  return out;
}

std::array<int, kVertexJoints> vertex_joint_ids(const SurfaceMesh& mesh, const std::vector<int>& parts) {
  const RestSkeleton& skeleton = rest_skeleton();
  std::array<int, kVertexJoints> ids{};
  int n = 0;
  ids[static_cast<std::size_t>(n++)] = extreme_vertex(mesh, parts, {kHead}, [](const Vector3d& p) { return p.z() - 2 * std::abs(p.x()); }, "nose");
  for (const int eye : {kRightEye, kLeftEye}) {
    const Vector3d pupil = skeleton.bone_ends[static_cast<std::size_t>(eye)];
    ids[static_cast<std::size_t>(n++)] = extreme_vertex(mesh, parts, {kHead}, [&](const Vector3d& p) { return -(p - pupil).norm(); }, "eye");
  }
  for (const double side : {-1.0, 1.0})  // right ear, then left: the farthest out at ear height
    ids[static_cast<std::size_t>(n++)] = extreme_vertex(
        mesh, parts, {kHead}, [side](const Vector3d& p) { return side * p.x() - 4 * std::abs(p.y() - 0.305); }, "ear");
  for (const bool left : {true, false}) {
    const double s = left ? 1.0 : -1.0;
    const int foot = left ? kLeftFoot : kRightFoot, ankle = left ? kLeftAnkle : kRightAnkle;
    const double inner = s * 0.095, outer = s * 0.125;  // the big toe lies inside x = 0.095, the small toes outside 0.125
    ids[static_cast<std::size_t>(n++)] = extreme_vertex(
        mesh, parts, {foot}, [&](const Vector3d& p) { return s * p.x() < std::abs(inner) ? p.z() : -1.0; }, "big toe");
    ids[static_cast<std::size_t>(n++)] = extreme_vertex(
        mesh, parts, {foot}, [&](const Vector3d& p) { return s * p.x() > std::abs(outer) ? p.z() : -1.0; }, "small toe");
    ids[static_cast<std::size_t>(n++)] = extreme_vertex(
        mesh, parts, {ankle}, [](const Vector3d& p) { return -p.z() - (p.y() - kFloorY); }, "heel");
  }
  for (const bool left : {true, false})
    for (const int digit : {kThumb, kIndex, kMiddle, kRing, kPinky}) {
      const int j = digit_joint(left, digit, 2);
      const Vector3d a = skeleton.joints[static_cast<std::size_t>(j)];
      const Vector3d dir = (skeleton.bone_ends[static_cast<std::size_t>(j)] - a).normalized();
      ids[static_cast<std::size_t>(n++)] =
          extreme_vertex(mesh, parts, {j}, [&](const Vector3d& p) { return (p - a).dot(dir); }, "finger tip");
    }
  return ids;
}

}  // namespace genzi::body::standin
