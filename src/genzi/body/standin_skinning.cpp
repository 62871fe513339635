#include "genzi/body/standin_skinning.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "genzi/body/standin_skeleton.h"
#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

using Eigen::Vector3d;

// Pinocchio's c: how strongly a vertex holds its own joint against the diffusion. 1 spreads a joint's
// weight about one bone distance past its region; 3 narrows the blend to ~0.6 of that, which keeps the
// belly off the thighs when the hips flex.
constexpr double kBinding = 3.0;

double distance_to_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Cotangent stiffness (clamped at zero, so the solution keeps the maximum principle and stays in [0, 1])
// and lumped vertex areas.
void laplacian(const SurfaceMesh& mesh, Eigen::SparseMatrix<double>& stiffness, Eigen::VectorXd& area) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<Eigen::Triplet<double>> entries;
  area = Eigen::VectorXd::Zero(n);
  for (const auto& f : mesh.faces) {
    const Vector3d& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Vector3d& b = mesh.vertices[static_cast<std::size_t>(f[1])];
    const Vector3d& c = mesh.vertices[static_cast<std::size_t>(f[2])];
    const double twice_area = (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) area[f[static_cast<std::size_t>(k)]] += twice_area / 6.0;
    if (twice_area <= 0) continue;
    for (int k = 0; k < 3; ++k) {
      // The angle at corner k is opposite the edge (k+1, k+2).
      const int i = f[static_cast<std::size_t>((k + 1) % 3)], j = f[static_cast<std::size_t>((k + 2) % 3)];
      const Vector3d& o = mesh.vertices[static_cast<std::size_t>(f[static_cast<std::size_t>(k)])];
      const Vector3d u = mesh.vertices[static_cast<std::size_t>(i)] - o, v = mesh.vertices[static_cast<std::size_t>(j)] - o;
      const double w = std::max(0.0, 0.5 * u.dot(v) / twice_area);
      entries.emplace_back(i, j, -w);
      entries.emplace_back(j, i, -w);
      entries.emplace_back(i, i, w);
      entries.emplace_back(j, j, w);
    }
  }
  stiffness.resize(n, n);
  stiffness.setFromTriplets(entries.begin(), entries.end());
}

}  // namespace

Eigen::MatrixXd skinning_weights(const SurfaceMesh& mesh, const std::vector<int>& parts) {
  const int n = static_cast<int>(mesh.vertices.size());
  require(static_cast<int>(parts.size()) == n, "stand-in skinning: one part per vertex expected");
  const RestSkeleton& skeleton = rest_skeleton();

  Eigen::SparseMatrix<double> stiffness;
  Eigen::VectorXd area;
  laplacian(mesh, stiffness, area);
  Eigen::VectorXd heat(n);  // H * area
  for (int v = 0; v < n; ++v) {
    const int j = parts[static_cast<std::size_t>(v)];
    const double d = std::max(1e-3, distance_to_segment(mesh.vertices[static_cast<std::size_t>(v)],
                                                        skeleton.joints[static_cast<std::size_t>(j)],
                                                        skeleton.bone_ends[static_cast<std::size_t>(j)]));
    heat[v] = kBinding * area[v] / (d * d);
  }
  Eigen::SparseMatrix<double> system = stiffness;
  for (int v = 0; v < n; ++v) system.coeffRef(v, v) += heat[v];
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
  require(solver.info() == Eigen::Success, "stand-in skinning: the heat system did not factor");

  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(n, kJoints);
  for (int j = 0; j < kJoints; ++j) {
    Eigen::VectorXd source = Eigen::VectorXd::Zero(n);
    bool any = false;
    for (int v = 0; v < n; ++v)
      if (parts[static_cast<std::size_t>(v)] == j) {
        source[v] = heat[v];
        any = true;
      }
    if (any) weights.col(j) = solver.solve(source).cwiseMax(0.0);
  }

  // Keep the strongest few per vertex (ties by joint index) and renormalise.
  std::array<int, kJoints> order;
  for (int v = 0; v < n; ++v) {
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + kMaxInfluences, order.end(), [&](int a, int b) {
      const double wa = weights(v, a), wb = weights(v, b);
      return wa != wb ? wa > wb : a < b;
    });
    double total = 0;
    for (int k = 0; k < kMaxInfluences; ++k) total += weights(v, order[static_cast<std::size_t>(k)]);
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(kJoints);
    if (total > 0) {
      for (int k = 0; k < kMaxInfluences; ++k) {
        const int j = order[static_cast<std::size_t>(k)];
        row[j] = weights(v, j) / total;
      }
    } else {  // cannot happen for a vertex that is its own heat source; kept rigid to its part if it does
      row[parts[static_cast<std::size_t>(v)]] = 1.0;
    }
    weights.row(v) = row;
  }
  return weights;
}

}  // namespace genzi::body::standin
