#include "genzi/lift/triangulation.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace genzi::lift {
namespace {

struct Observation {
  const geometry::Camera* camera;
  Eigen::Vector2d xy;            // of the image width, as ViewTargets holds it
  Eigen::Vector3d origin, unit;  // the ray through it
  double score;
};

double reprojection_error(const Observation& o, const Eigen::Vector3d& x) {
  if (o.camera->depth(x) <= 0) return std::numeric_limits<double>::infinity();
  return (o.camera->project(x) / double(o.camera->width) - o.xy).norm();
}

// The point closest to two rays, the midpoint of their common perpendicular; none when they are (nearly)
// parallel or it lies behind either camera.
std::optional<Eigen::Vector3d> closest_point(const Observation& a, const Observation& b) {
  const Eigen::Vector3d w = a.origin - b.origin;
  const double d = a.unit.dot(b.unit);
  const double denominator = 1.0 - d * d;
  if (denominator < 1e-3) return std::nullopt;  // rays within about 1.8 degrees: depth barely determined
  const double s = (d * b.unit.dot(w) - a.unit.dot(w)) / denominator;
  const double t = (b.unit.dot(w) - d * a.unit.dot(w)) / denominator;
  if (s <= 0 || t <= 0) return std::nullopt;
  return 0.5 * ((a.origin + s * a.unit) + (b.origin + t * b.unit));
}

// The point with the least score-weighted sum of squared distances to the rays.
std::optional<Eigen::Vector3d> least_squares_point(const std::vector<const Observation*>& rays) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Observation* o : rays) {
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - o->unit * o->unit.transpose();
    a += o->score * projector;
    b += o->score * projector * o->origin;
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (lu.rank() < 3) return std::nullopt;
  return Eigen::Vector3d(lu.solve(b));
}

// MSAC cost of a candidate: truncated squared errors over every observation, and its inliers.
double msac_cost(const std::vector<Observation>& observations, const Eigen::Vector3d& x, double threshold,
                 std::vector<const Observation*>* inliers) {
  double cost = 0;
  if (inliers) inliers->clear();
  for (const Observation& o : observations) {
    const double e = reprojection_error(o, x);
    cost += std::min(e * e, threshold * threshold);
    if (e < threshold && inliers) inliers->push_back(&o);
  }
  return cost;
}

std::optional<TriangulatedTarget> triangulate(const std::vector<Observation>& observations,
                                              const TriangulationOptions& options) {
  if (int(observations.size()) < std::max(2, options.min_inlier_views)) return std::nullopt;
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < observations.size(); ++i)
    for (std::size_t j = i + 1; j < observations.size(); ++j) {
      const auto x = closest_point(observations[i], observations[j]);
      if (!x) continue;
      const double cost = msac_cost(observations, *x, options.inlier_error, nullptr);
      if (cost < best_cost) best_cost = cost, best = *x;
    }
  if (!std::isfinite(best_cost)) return std::nullopt;
  std::vector<const Observation*> inliers;
  for (int round = 0; round < 2; ++round) {
    msac_cost(observations, best, options.inlier_error, &inliers);
    if (int(inliers.size()) < options.min_inlier_views) return std::nullopt;
    const auto refined = least_squares_point(inliers);
    if (!refined) return std::nullopt;
    best = *refined;
  }
  msac_cost(observations, best, options.inlier_error, &inliers);
  if (int(inliers.size()) < options.min_inlier_views) return std::nullopt;
  TriangulatedTarget out;
  out.position = best;
  out.inlier_views = int(inliers.size());
  for (const Observation* o : inliers) out.mean_error += reprojection_error(*o, best) / double(inliers.size());
  return out;
}

}  // namespace

std::array<std::optional<TriangulatedTarget>, kNumFitTargets> triangulate_targets(
    const std::vector<geometry::Camera>& cameras, const std::vector<ViewTargets>& targets,
    const TriangulationOptions& options) {
  std::array<std::optional<TriangulatedTarget>, kNumFitTargets> out;
  const std::size_t views = std::min(cameras.size(), targets.size());
  for (int k = 0; k < kNumFitTargets; ++k) {
    std::vector<Observation> observations;
    for (std::size_t v = 0; v < views; ++v) {
      const double score = targets[v].score[std::size_t(k)];
      if (!(score >= options.score_thresh)) continue;
      const Eigen::Vector2d xy = targets[v].xy[std::size_t(k)];
      const geometry::CameraRay ray = cameras[v].pixel_ray(xy.x() * cameras[v].width, xy.y() * cameras[v].width);
      observations.push_back({&cameras[v], xy, ray.origin, ray.direction.normalized(), score});
    }
    out[std::size_t(k)] = triangulate(observations, options);
  }
  return out;
}

}  // namespace genzi::lift
