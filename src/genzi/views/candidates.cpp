#include "genzi/views/candidates.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "genzi/geometry/camera.h"

namespace genzi::views {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

}  // namespace

std::vector<Eigen::Vector3d> fibonacci_sphere(int n) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(std::max(n, 0));
  const double phi = std::numbers::pi * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < n; ++i) {
    const double y = n > 1 ? 1.0 - 2.0 * i / double(n - 1) : 0.0;
    const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
    const double theta = phi * i;
    points.push_back(Eigen::Vector3d(r * std::cos(theta), y, r * std::sin(theta)).normalized());
  }
  return points;
}

std::vector<Candidate> candidate_eyes(const Eigen::Vector3d& point, const std::optional<Eigen::Vector3d>& normal,
                                      const ViewOptions& options) {
  const Eigen::Vector3d up = geometry::normalise_clamped(options.up);
  const double min_angle = 90.0 - options.max_elevation_deg;
  const double max_angle = 90.0 - options.min_elevation_deg;
  const bool use_normal = options.use_at_normal && normal.has_value();
  const Eigen::Vector3d n = use_normal ? geometry::normalise_clamped(*normal) : Eigen::Vector3d::Zero();
  std::vector<Candidate> candidates;
  const std::vector<Eigen::Vector3d> sphere = fibonacci_sphere(options.num_candidates);
  for (int i = 0; i < int(sphere.size()); ++i) {
    const Eigen::Vector3d& d = sphere[i];
    const double to_up = angle_deg(d, up);
    if (!(to_up > min_angle && to_up < max_angle)) continue;
    if (use_normal && !(angle_deg(d, n) < options.normal_cone_deg)) continue;
    candidates.push_back({i, d, point + options.distance * d});
  }
  return candidates;
}

}  // namespace genzi::views
