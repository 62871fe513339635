#include "genzi/imagine/ascent_direction.h"

#include <cmath>
#include <numbers>

namespace genzi::imagine {

std::optional<Eigen::Vector3d> ascent_direction(const scene::RayIndex& index, const Eigen::Vector3d& point_world) {
  constexpr int kDirections = 16;
  constexpr double kReach = 0.35, kProbeHeight = 0.6, kMinRise = 0.08, kMaxRise = 0.45;
  std::optional<Eigen::Vector3d> best;
  double best_rise = kMinRise;
  for (int i = 0; i < kDirections; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / kDirections;
    const Eigen::Vector3d direction(std::cos(angle), std::sin(angle), 0.0);
    const Eigen::Vector3d origin = point_world + kReach * direction + Eigen::Vector3d(0, 0, kProbeHeight);
    const scene::Ray ray{.origin = origin.cast<float>(), .direction = Eigen::Vector3f(0, 0, -1), .tnear = 0.f,
                         .tfar = float(kProbeHeight + 0.5)};
    const scene::Hit hit = index.intersect(ray);
    if (!hit.hit()) continue;
    const double rise = kProbeHeight - hit.t;
    if (rise >= best_rise && rise <= kMaxRise) {
      best_rise = rise;
      best = direction;
    }
  }
  return best;
}

}  // namespace genzi::imagine
