#include "genzi/body/standin_regressor.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

using Eigen::Vector3d;

// Weights w_i = prior_i exp(lambda . x_i) / Z with sum w_i x_i = 0 (x_i = vertex - joint): lambda minimises
// the convex log-partition log sum prior_i exp(lambda . x_i), which has a minimum iff the origin is
// strictly inside the hull of the x_i. Returns nothing when it is not (lambda runs away).
std::optional<Eigen::VectorXd> max_entropy_weights(const std::vector<Vector3d>& x, const Eigen::VectorXd& prior) {
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Vector3d lambda = Vector3d::Zero();
  auto evaluate = [&](const Vector3d& l, Eigen::VectorXd& w) {
    double top = -std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) top = std::max(top, l.dot(x[static_cast<std::size_t>(i)]));
    double z = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      w[i] = prior[i] * std::exp(l.dot(x[static_cast<std::size_t>(i)]) - top);
      z += w[i];
    }
    w /= z;
    return std::log(z) + top;  // log-partition
  };
  Eigen::VectorXd w(n), trial(n);
  double f = evaluate(lambda, w);
  for (int it = 0; it < 200; ++it) {
    Vector3d g = Vector3d::Zero();
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
      g += w[i] * x[static_cast<std::size_t>(i)];
      h += w[i] * x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)].transpose();
    }
    h -= g * g.transpose();
    if (g.norm() < 1e-13) return w;
    const Vector3d step = -h.ldlt().solve(g);
    if (!step.allFinite()) return std::nullopt;
    double t = 1.0;
    for (;; t *= 0.5) {
      if (t < 1e-10) return std::nullopt;
      const double ft = evaluate(lambda + t * step, trial);
      if (ft <= f + 1e-4 * t * g.dot(step)) {
        lambda += t * step;
        f = ft;
        w = trial;
        break;
      }
    }
    if (lambda.norm() > 1e5) return std::nullopt;  // the joint is on or outside the hull
  }
  return std::nullopt;
}

}  // namespace

Eigen::MatrixXd joint_regressor(const std::vector<Vector3d>& vertices, const std::array<Vector3d, kJoints>& joints) {
  const std::size_t n = vertices.size();
  Eigen::MatrixXd regressor = Eigen::MatrixXd::Zero(kJoints, static_cast<Eigen::Index>(n));
  std::vector<int> order(n);
  std::vector<double> distance(n);
  for (int j = 0; j < kJoints; ++j) {
    const Vector3d& joint = joints[static_cast<std::size_t>(j)];
    for (std::size_t i = 0; i < n; ++i) distance[i] = (vertices[i] - joint).norm();
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return distance[static_cast<std::size_t>(a)] < distance[static_cast<std::size_t>(b)];
    });
    bool done = false;
    for (std::size_t k = 24; !done; k = std::min(n, k * 3 / 2)) {
      // A Gaussian prior over the ring favours its nearer vertices; the exponential tilt then moves the
      // weighted mean onto the joint.
      const double sigma = 0.5 * distance[static_cast<std::size_t>(order[k - 1])];
      std::vector<Vector3d> x(k);
      Eigen::VectorXd prior(static_cast<Eigen::Index>(k));
      for (std::size_t r = 0; r < k; ++r) {
        const std::size_t i = static_cast<std::size_t>(order[r]);
        x[r] = vertices[i] - joint;
        prior[static_cast<Eigen::Index>(r)] = std::exp(-0.5 * (distance[i] / sigma) * (distance[i] / sigma));
      }
      if (const auto w = max_entropy_weights(x, prior)) {
        for (std::size_t r = 0; r < k; ++r) regressor(j, order[r]) = (*w)[static_cast<Eigen::Index>(r)];
        done = true;
      } else {
        require(k < n, "stand-in regressor: a joint lies outside the body mesh", {.field = "J_regressor", .value = std::to_string(j)});
      }
    }
  }
  return regressor;
}

}  // namespace genzi::body::standin
