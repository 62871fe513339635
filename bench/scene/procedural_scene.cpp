#include "procedural_scene.h"

#include <cmath>
#include <numbers>
#include <random>

namespace genzi::bench {
namespace {

using Eigen::Vector3f;
using scene::TriangleMesh;

// A grid of n x m quads spanning origin + [0, 1] * u + [0, 1] * v.
void add_grid(TriangleMesh& mesh, const Vector3f& origin, const Vector3f& u, const Vector3f& v, int n, int m) {
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= m; ++j) mesh.positions.push_back(origin + u * (float(i) / n) + v * (float(j) / m));
  }
  const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(i * (m + 1) + j); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      mesh.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
}

void add_box(TriangleMesh& mesh, const Vector3f& lo, const Vector3f& hi, int n) {
  const Vector3f d = hi - lo;
  const Vector3f x(d.x(), 0, 0), y(0, d.y(), 0), z(0, 0, d.z());
  add_grid(mesh, lo, y, x, n, n);
  add_grid(mesh, lo + z, x, y, n, n);
  add_grid(mesh, lo, x, z, n, n);
  add_grid(mesh, lo + y, z, x, n, n);
  add_grid(mesh, lo, z, y, n, n);
  add_grid(mesh, lo + x, y, z, n, n);
}

void add_sphere(TriangleMesh& mesh, const Vector3f& c, float r, int rings, int segments) {
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  for (int i = 0; i <= rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      mesh.positions.push_back(c + r * Vector3f(float(std::sin(theta) * std::cos(phi)),
                                                float(std::sin(theta) * std::sin(phi)), float(std::cos(theta))));
    }
  }
  const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(i * (segments + 1) + j); };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      mesh.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
}

}  // namespace

TriangleMesh make_furnished_room(std::size_t target_triangles) {
  TriangleMesh mesh;
  const float W = 8, D = 6, H = 3;
  add_grid(mesh, {0, 0, 0}, {0, D, 0}, {W, 0, 0}, 120, 160);  // floor
  add_grid(mesh, {0, 0, H}, {W, 0, 0}, {0, D, 0}, 160, 120);  // ceiling
  add_grid(mesh, {0, 0, 0}, {W, 0, 0}, {0, 0, H}, 160, 60);
  add_grid(mesh, {0, D, 0}, {0, 0, H}, {W, 0, 0}, 60, 160);
  add_grid(mesh, {0, 0, 0}, {0, 0, H}, {0, D, 0}, 60, 120);
  add_grid(mesh, {W, 0, 0}, {0, D, 0}, {0, 0, H}, 120, 60);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  int object = 0;
  while (mesh.faces.size() < target_triangles) {
    const Vector3f at(0.5f + 7.f * unit(rng), 0.5f + 5.f * unit(rng), 0.f);
    if (object++ % 2 == 0) {
      const float r = 0.1f + 0.3f * unit(rng);
      add_sphere(mesh, at + Vector3f(0, 0, r + 0.4f * unit(rng)), r, 64, 128);  // 16 k triangles
    } else {
      const Vector3f size(0.3f + 1.2f * unit(rng), 0.3f + 0.8f * unit(rng), 0.3f + 0.8f * unit(rng));
      add_box(mesh, at - Vector3f(size.x() / 2, size.y() / 2, 0), at + Vector3f(size.x() / 2, size.y() / 2, size.z()),
              24);  // 6.9 k triangles
    }
  }
  return mesh;
}

}  // namespace genzi::bench
