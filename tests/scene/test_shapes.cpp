#include "test_shapes.h"

#include <cmath>
#include <numbers>
#include <utility>

namespace genzi::scene::test {

TriangleMesh make_quad(float half, float height) {
  TriangleMesh mesh;
  mesh.positions = {{-half, -half, height}, {half, -half, height}, {half, half, height}, {-half, half, height}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

TriangleMesh make_open_stairs(int steps, float width, float depth, float rise) {
  TriangleMesh mesh;
  auto add_quad = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                      const Eigen::Vector3f& d) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), {a, b, c, d});
    mesh.faces.push_back({base, base + 1, base + 2});
    mesh.faces.push_back({base, base + 2, base + 3});
  };
  for (int k = 0; k < steps; ++k) {
    const float y0 = k * depth, y1 = (k + 1) * depth, z0 = k * rise, z1 = (k + 1) * rise;
    add_quad({0.f, y0, z0}, {width, y0, z0}, {width, y0, z1}, {0.f, y0, z1});  // riser, counter-clockwise from -y
    add_quad({0.f, y0, z1}, {width, y0, z1}, {width, y1, z1}, {0.f, y1, z1});  // tread, counter-clockwise from +z
  }
  return mesh;
}

TriangleMesh make_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max, bool open_top) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.positions.emplace_back((i & 1) ? max.x() : min.x(), (i & 2) ? max.y() : min.y(), (i & 4) ? max.z() : min.z());
  }
  // Each face as a quad wound counter-clockwise seen from outside.
  const std::uint32_t quads[6][4] = {
      {0, 2, 3, 1},  // -z
      {4, 5, 7, 6},  // +z
      {0, 1, 5, 4},  // -y
      {2, 6, 7, 3},  // +y
      {0, 4, 6, 2},  // -x
      {1, 3, 7, 5},  // +x
  };
  for (int q = 0; q < 6; ++q) {
    if (open_top && q == 1) continue;
    mesh.faces.push_back({quads[q][0], quads[q][1], quads[q][2]});
    mesh.faces.push_back({quads[q][0], quads[q][2], quads[q][3]});
  }
  return mesh;
}

TriangleMesh make_sphere(const Eigen::Vector3f& center, float radius, int rings, int segments) {
  TriangleMesh mesh;
  const double pi = std::numbers::pi;
  mesh.positions.push_back(center + Eigen::Vector3f(0, 0, radius));
  for (int r = 1; r < rings; ++r) {
    const double theta = pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * pi * s / segments;
      mesh.positions.push_back(center + radius * Eigen::Vector3f(static_cast<float>(std::sin(theta) * std::cos(phi)),
                                                                 static_cast<float>(std::sin(theta) * std::sin(phi)),
                                                                 static_cast<float>(std::cos(theta))));
    }
  }
  mesh.positions.push_back(center - Eigen::Vector3f(0, 0, radius));
  const auto ring_vertex = [&](int r, int s) { return static_cast<std::uint32_t>(1 + (r - 1) * segments + s % segments); };
  const auto bottom = static_cast<std::uint32_t>(mesh.positions.size() - 1);
  for (int s = 0; s < segments; ++s) {
    mesh.faces.push_back({0, ring_vertex(1, s), ring_vertex(1, s + 1)});
    for (int r = 1; r + 1 < rings; ++r) {
      mesh.faces.push_back({ring_vertex(r, s), ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1)});
      mesh.faces.push_back({ring_vertex(r, s), ring_vertex(r + 1, s + 1), ring_vertex(r, s + 1)});
    }
    mesh.faces.push_back({ring_vertex(rings - 1, s), bottom, ring_vertex(rings - 1, s + 1)});
  }
  return mesh;
}

TriangleMesh flip_winding(TriangleMesh mesh) {
  for (auto& face : mesh.faces) std::swap(face[1], face[2]);
  return mesh;
}

}  // namespace genzi::scene::test
