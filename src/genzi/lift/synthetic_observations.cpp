#include "genzi/lift/synthetic_observations.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <string>

#include "genzi/body/vertex_joints.h"
#include "genzi/core/error.h"

namespace genzi::lift {

namespace {

void require_fraction(double value, const char* field) {
  require(std::isfinite(value) && value >= 0 && value <= 1, "a corruption fraction must lie in [0, 1]",
          {.field = field, .value = std::to_string(value), .expected = "0 <= value <= 1"});
}

void require_range(double lo, double hi, const char* field) {
  require(std::isfinite(lo) && std::isfinite(hi) && lo >= 0 && lo <= hi, "a corruption range must be ordered",
          {.field = field, .value = std::to_string(lo) + ".." + std::to_string(hi), .expected = "0 <= min <= max"});
}

// The 17 targets as a perfect detector reports them in one view: pixel / image size.
std::array<Eigen::Vector2d, kNumFitTargets> project(const geometry::Camera& camera, const FitJoints& joints) {
  std::array<Eigen::Vector2d, kNumFitTargets> xy;
  for (std::size_t i = 0; i < xy.size(); ++i) xy[i] = camera.project(joints[i]) / double(camera.width);
  return xy;
}

}  // namespace

std::string_view outlier_kind_name(OutlierKind kind) {
  switch (kind) {
    case OutlierKind::none: return "none";
    case OutlierKind::other_pose: return "other_pose";
    case OutlierKind::left_right_swap: return "left_right_swap";
    case OutlierKind::shifted: return "shifted";
  }
  return "?";
}

CorruptionOptions CorruptionOptions::clean() {
  CorruptionOptions options;
  options.noise_sigma = 0;
  options.dropout_fraction = 0;
  options.outlier_view_fraction = 0;
  options.score_min = options.score_max = 1.0;
  return options;
}

std::array<int, kNumFitTargets> left_right_swap() {
  const auto joints = fit_target_joints();
  std::array<int, kNumFitTargets> twin{};
  for (int i = 0; i < kNumFitTargets; ++i) {
    const std::string name(body::kJointNames[std::size_t(joints[std::size_t(i)])]);
    std::string mirrored = name;
    if (name.rfind("left_", 0) == 0) mirrored = "right_" + name.substr(5);
    if (name.rfind("right_", 0) == 0) mirrored = "left_" + name.substr(6);
    twin[std::size_t(i)] = i;
    for (int k = 0; k < kNumFitTargets; ++k)
      if (body::kJointNames[std::size_t(joints[std::size_t(k)])] == mirrored) twin[std::size_t(i)] = k;
  }
  return twin;
}

SyntheticObservations synthesize_observations(const std::vector<geometry::Camera>& cameras, const FitJoints& truth,
                                              const FitJoints& decoy, const CorruptionOptions& options) {
  require(!cameras.empty(), "synthetic observations need at least one camera", {.field = "cameras"});
  require(std::isfinite(options.noise_sigma) && options.noise_sigma >= 0, "the noise sigma must be >= 0",
          {.field = "noise_sigma", .value = std::to_string(options.noise_sigma)});
  require_fraction(options.dropout_fraction, "dropout_fraction");
  require_fraction(options.outlier_view_fraction, "outlier_view_fraction");
  require_range(options.shift_min, options.shift_max, "shift");
  require_range(options.score_min, options.score_max, "score");
  require_range(options.dropped_score_min, options.dropped_score_max, "dropped_score");

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const std::size_t num_views = cameras.size();

  SyntheticObservations out;
  out.outlier_kind.assign(num_views, OutlierKind::none);
  const auto num_outliers = std::size_t(std::lround(options.outlier_view_fraction * double(num_views)));
  std::vector<std::size_t> order(num_views);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  // The kinds take turns from a random start, so every kind occurs once there are three outliers.
  const auto first_kind = std::size_t(rng() % 3);
  for (std::size_t k = 0; k < num_outliers; ++k)
    out.outlier_kind[order[k]] = static_cast<OutlierKind>(1 + (first_kind + k) % 3);

  const auto twin = left_right_swap();
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t v = 0; v < num_views; ++v) {
    ViewTargets view;
    view.view = int(v);
    const OutlierKind kind = out.outlier_kind[v];
    const auto clean = project(cameras[v], kind == OutlierKind::other_pose ? decoy : truth);
    Eigen::Vector2d shift = Eigen::Vector2d::Zero();
    if (kind == OutlierKind::shifted) {
      const double angle = uniform(0, 2 * std::numbers::pi);
      shift = uniform(options.shift_min, options.shift_max) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    for (std::size_t i = 0; i < view.xy.size(); ++i) {
      const std::size_t source = kind == OutlierKind::left_right_swap ? std::size_t(twin[i]) : i;
      view.xy[i] = clean[source] + shift;
      if (options.noise_sigma > 0)
        view.xy[i] += options.noise_sigma * Eigen::Vector2d(noise(rng), noise(rng));
      view.score[i] = uniform(options.score_min, options.score_max);
    }
    out.targets.push_back(view);
    if (kind != OutlierKind::none) out.outlier_views.push_back(int(v));
  }

  const std::size_t total = num_views * std::size_t(kNumFitTargets);
  const auto num_dropped = std::size_t(std::lround(options.dropout_fraction * double(total)));
  std::vector<std::size_t> keypoints(total);
  std::iota(keypoints.begin(), keypoints.end(), 0);
  std::shuffle(keypoints.begin(), keypoints.end(), rng);
  for (std::size_t k = 0; k < num_dropped; ++k) {
    ViewTargets& view = out.targets[keypoints[k] / kNumFitTargets];
    const std::size_t i = keypoints[k] % kNumFitTargets;
    view.xy[i] = Eigen::Vector2d(unit(rng), unit(rng));
    view.score[i] = uniform(options.dropped_score_min, options.dropped_score_max);
  }
  out.dropped_keypoints = int(num_dropped);
  return out;
}

}  // namespace genzi::lift
