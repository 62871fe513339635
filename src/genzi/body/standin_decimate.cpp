#include "genzi/body/standin_decimate.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

namespace genzi::body::standin {
namespace {

using Eigen::Matrix4d;
using Eigen::Vector3d;
using Eigen::Vector4d;

double quality(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const double sum = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  if (sum <= 0) return 0;
  return 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / sum;
}

struct Candidate {
  double cost;
  int u, v;
  int version_u, version_v;
  bool operator>(const Candidate& o) const {
    if (cost != o.cost) return cost > o.cost;
    if (u != o.u) return u > o.u;
    return v > o.v;
  }
};

class Decimator {
 public:
  Decimator(SurfaceMesh& mesh, const DecimateOptions& options) : mesh_(mesh), options_(options) {
    const std::size_t n = mesh.vertices.size();
    faces_of_.resize(n);
    quadric_.assign(n, Matrix4d::Zero());
    version_.assign(n, 0);
    dead_vertex_.assign(n, 0);
    dead_face_.assign(mesh.faces.size(), 0);
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const auto& t = mesh.faces[f];
      for (const int v : t) faces_of_[static_cast<std::size_t>(v)].push_back(static_cast<int>(f));
      const Vector3d& a = P(t[0]);
      const Vector3d n3 = (P(t[1]) - a).cross(P(t[2]) - a);
      const double twice_area = n3.norm();
      if (twice_area <= 0) continue;
      const Vector3d normal = n3 / twice_area;
      const Vector4d plane(normal.x(), normal.y(), normal.z(), -normal.dot(a));
      const Matrix4d k = 0.5 * twice_area * plane * plane.transpose();  // area-weighted plane quadric
      for (const int v : t) quadric_[static_cast<std::size_t>(v)] += k;
    }
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const auto& t = mesh.faces[f];
      for (int e = 0; e < 3; ++e)
        if (t[static_cast<std::size_t>(e)] < t[static_cast<std::size_t>((e + 1) % 3)])
          push(t[static_cast<std::size_t>(e)], t[static_cast<std::size_t>((e + 1) % 3)]);
    }
  }

  void run() {
    while (!heap_.empty()) {
      const Candidate c = heap_.top();
      heap_.pop();
      if (dead_vertex_[static_cast<std::size_t>(c.u)] || dead_vertex_[static_cast<std::size_t>(c.v)]) continue;
      if (version_[static_cast<std::size_t>(c.u)] != c.version_u || version_[static_cast<std::size_t>(c.v)] != c.version_v)
        continue;
      const Vector3d p = target(c.u, c.v);
      if (!allowed(c.u, c.v, p)) continue;
      collapse(c.u, c.v, p);
    }
    compact();
  }

 private:
  const Vector3d& P(int v) const { return mesh_.vertices[static_cast<std::size_t>(v)]; }

  void neighbours(int v, std::vector<int>& out) const {
    out.clear();
    for (const int f : faces_of_[static_cast<std::size_t>(v)]) {
      if (dead_face_[static_cast<std::size_t>(f)]) continue;
      for (const int w : mesh_.faces[static_cast<std::size_t>(f)])
        if (w != v) out.push_back(w);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

  // The collapse target: the quadric's minimiser when it is well defined and stays near the edge,
  // else the best of the ends and the midpoint.
  Vector3d target(int u, int v) const {
    const Matrix4d q = quadric_[static_cast<std::size_t>(u)] + quadric_[static_cast<std::size_t>(v)];
    auto error = [&](const Vector3d& p) {
      const Vector4d h(p.x(), p.y(), p.z(), 1.0);
      return h.dot(q * h);
    };
    const Vector3d mid = 0.5 * (P(u) + P(v));
    Vector3d best = mid;
    double best_error = error(mid);
    for (const Vector3d& p : {P(u), P(v)}) {
      const double e = error(p);
      if (e < best_error) {
        best_error = e;
        best = p;
      }
    }
    const Eigen::Matrix3d a = q.topLeftCorner<3, 3>();
    if (std::abs(a.determinant()) > 1e-30) {
      const Vector3d p = -(a.inverse() * q.topRightCorner<3, 1>());  // closed-form 3x3 inverse
      if ((p - mid).norm() < 0.75 * (P(u) - P(v)).norm() && error(p) < best_error) best = p;
    }
    return best;
  }

  // Priority: edge length relative to the local target, plus the quadric error at the midpoint (which
  // bounds the error at the optimal target) in the same units; the target itself is found when popped.
  void push(int u, int v) {
    if (u > v) std::swap(u, v);
    const Vector3d mid = 0.5 * (P(u) + P(v));
    const Vector4d h(mid.x(), mid.y(), mid.z(), 1.0);
    const double error = std::max(0.0, h.dot((quadric_[static_cast<std::size_t>(u)] + quadric_[static_cast<std::size_t>(v)]) * h));
    const double length = (P(u) - P(v)).norm();
    const double s = options_.target_edge(mid);
    const double cost = (length / s) * (length / s) + error / (s * s * s * s);
    heap_.push({cost, u, v, version_[static_cast<std::size_t>(u)], version_[static_cast<std::size_t>(v)]});
  }

  bool allowed(int u, int v, const Vector3d& p) {
    // Link condition: the two ends share exactly the two vertices opposite the edge.
    std::vector<int>& nu = scratch_u_;
    std::vector<int>& nv = scratch_v_;
    neighbours(u, nu);
    neighbours(v, nv);
    std::size_t common = 0;
    for (std::size_t i = 0, j = 0; i < nu.size() && j < nv.size();) {
      if (nu[i] < nv[j]) {
        ++i;
      } else if (nv[j] < nu[i]) {
        ++j;
      } else {
        ++common;
        ++i;
        ++j;
      }
    }
    if (common != 2) return false;
    if (nu.size() <= 3 || nv.size() <= 3) return false;

    const double limit = options_.max_edge_factor * options_.target_edge(p);
    for (const std::vector<int>* list : {&nu, &nv})
      for (const int w : *list)
        if (w != u && w != v && (P(w) - p).norm() > limit) return false;

    for (const int end : {u, v})
      for (const int f : faces_of_[static_cast<std::size_t>(end)]) {
        if (dead_face_[static_cast<std::size_t>(f)]) continue;
        const auto& t = mesh_.faces[static_cast<std::size_t>(f)];
        if (std::find(t.begin(), t.end(), end == u ? v : u) != t.end()) continue;  // removed by the collapse
        std::array<Vector3d, 3> before, after;
        for (int k = 0; k < 3; ++k) {
          before[static_cast<std::size_t>(k)] = P(t[static_cast<std::size_t>(k)]);
          after[static_cast<std::size_t>(k)] = t[static_cast<std::size_t>(k)] == end ? p : before[static_cast<std::size_t>(k)];
        }
        const Vector3d n0 = (before[1] - before[0]).cross(before[2] - before[0]);
        const Vector3d n1 = (after[1] - after[0]).cross(after[2] - after[0]);
        if (n1.norm() <= 0 || n0.norm() <= 0) return false;
        if (n0.normalized().dot(n1.normalized()) < options_.max_normal_turn_cos) return false;
        const double q1 = quality(after[0], after[1], after[2]);
        if (q1 < options_.min_quality && q1 < quality(before[0], before[1], before[2])) return false;
      }
    return true;
  }

  void collapse(int u, int v, const Vector3d& p) {
    auto& fu = faces_of_[static_cast<std::size_t>(u)];
    for (const int f : faces_of_[static_cast<std::size_t>(v)]) {
      if (dead_face_[static_cast<std::size_t>(f)]) continue;
      auto& t = mesh_.faces[static_cast<std::size_t>(f)];
      if (std::find(t.begin(), t.end(), u) != t.end()) {
        dead_face_[static_cast<std::size_t>(f)] = 1;
        continue;
      }
      for (int& w : t)
        if (w == v) w = u;
      fu.push_back(f);
    }
    fu.erase(std::remove_if(fu.begin(), fu.end(), [&](int f) { return dead_face_[static_cast<std::size_t>(f)] != 0; }),
             fu.end());
    faces_of_[static_cast<std::size_t>(v)].clear();
    dead_vertex_[static_cast<std::size_t>(v)] = 1;
    mesh_.vertices[static_cast<std::size_t>(u)] = p;
    quadric_[static_cast<std::size_t>(u)] += quadric_[static_cast<std::size_t>(v)];
    ++version_[static_cast<std::size_t>(u)];
    neighbours(u, scratch_u_);
    for (const int w : scratch_u_) push(u, w);
  }

  void compact() {
    std::vector<int> remap(mesh_.vertices.size(), -1);
    std::vector<Vector3d> vertices;
    for (std::size_t v = 0; v < mesh_.vertices.size(); ++v)
      if (!dead_vertex_[v]) {
        remap[v] = static_cast<int>(vertices.size());
        vertices.push_back(mesh_.vertices[v]);
      }
    std::vector<std::array<int, 3>> faces;
    for (std::size_t f = 0; f < mesh_.faces.size(); ++f)
      if (!dead_face_[f]) {
        const auto& t = mesh_.faces[f];
        faces.push_back({remap[static_cast<std::size_t>(t[0])], remap[static_cast<std::size_t>(t[1])],
                         remap[static_cast<std::size_t>(t[2])]});
      }
    mesh_.vertices = std::move(vertices);
    mesh_.faces = std::move(faces);
  }

  SurfaceMesh& mesh_;
  const DecimateOptions& options_;
  std::vector<std::vector<int>> faces_of_;
  std::vector<Matrix4d> quadric_;
  std::vector<int> version_;
  std::vector<char> dead_vertex_, dead_face_;
  std::vector<int> scratch_u_, scratch_v_;  // neighbour lists, reused
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> heap_;
};

}  // namespace

void decimate(SurfaceMesh& mesh, const DecimateOptions& options) {
  Decimator decimator(mesh, options);
  decimator.run();
}

void relax(SurfaceMesh& mesh, int iterations, const std::function<Vector3d(const Vector3d&)>& project) {
  const std::size_t n = mesh.vertices.size();
  std::vector<std::vector<int>> faces_of(n), neighbours(n);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto& t = mesh.faces[f];
      faces_of[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])].push_back(static_cast<int>(f));
      neighbours[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])].push_back(t[static_cast<std::size_t>((k + 1) % 3)]);
    }
  auto normal_of = [&](std::size_t f, const std::vector<Vector3d>& P) {
    const auto& t = mesh.faces[f];
    return (P[static_cast<std::size_t>(t[1])] - P[static_cast<std::size_t>(t[0])])
        .cross(P[static_cast<std::size_t>(t[2])] - P[static_cast<std::size_t>(t[0])]);
  };
  // Gauss-Seidel in vertex order (deterministic), each move checked against the current neighbours.
  std::vector<Vector3d>& P = mesh.vertices;
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t v = 0; v < n; ++v) {
      Vector3d normal = Vector3d::Zero();
      for (const int f : faces_of[v]) normal += normal_of(static_cast<std::size_t>(f), P);
      if (normal.norm() <= 0 || neighbours[v].empty()) continue;
      normal.normalize();
      Vector3d centroid = Vector3d::Zero();
      for (const int w : neighbours[v]) centroid += P[static_cast<std::size_t>(w)];
      centroid /= static_cast<double>(neighbours[v].size());
      Vector3d step = 0.5 * (centroid - P[v]);
      step -= step.dot(normal) * normal;
      const Vector3d old = P[v];
      std::vector<Vector3d> before;
      for (const int f : faces_of[v]) before.push_back(normal_of(static_cast<std::size_t>(f), P));
      P[v] = project(old + step);
      for (std::size_t k = 0; k < faces_of[v].size(); ++k) {
        const Vector3d after = normal_of(static_cast<std::size_t>(faces_of[v][k]), P);
        if (after.norm() <= 0 || before[k].normalized().dot(after.normalized()) < 0.5) {
          P[v] = old;
          break;
        }
      }
    }
  }
}

}  // namespace genzi::body::standin
