#include "procedural_scene.h"

#include <cmath>
#include <numbers>

namespace genzi::test {

using scene::SceneBuilder;

namespace {

void furnish(SceneBuilder& b) {
  const int floor = b.material({0.6f, 0.5f, 0.4f});
  const int walls = b.material({0.8f, 0.8f, 0.75f});
  const int wood = b.material({0.5f, 0.3f, 0.15f});
  const int fabric = b.material({0.2f, 0.3f, 0.6f});
  b.room({-3.f, -2.5f, 0.f}, {3.f, 2.5f, 3.f}, floor, walls);
  b.box({-1.0f, 0.3f, 0.70f}, {0.4f, 1.1f, 0.75f}, wood);  // table top
  for (const float x : {-0.95f, 0.30f}) {
    for (const float y : {0.35f, 1.0f}) b.box({x, y, 0.f}, {x + 0.05f, y + 0.05f, 0.70f}, wood);
  }
  b.box({0.8f, -1.0f, 0.f}, {1.2f, -0.6f, 0.45f}, fabric);  // stool
  b.box({-2.9f, -2.0f, 0.f}, {-2.5f, 0.5f, 1.8f}, wood);    // shelf against the x = -3 wall
}

}  // namespace

scene::Scene make_room() {
  SceneBuilder b;
  furnish(b);
  return b.build("procedural room");
}

scene::Scene make_dense_room(std::size_t triangles) {
  SceneBuilder b;
  furnish(b);
  const int paint = b.material({0.7f, 0.2f, 0.2f});
  // A grid of spheres over the floor, each 2 * 128 * 64 = 16 k triangles, kept clear of the stool so its seat
  // stays a free interaction point.
  constexpr int rings = 64, segments = 128;
  const std::size_t per_sphere = std::size_t(2 * rings - 2) * segments;
  const std::size_t count = (triangles > b.num_faces() ? triangles - b.num_faces() : 0) / per_sphere;
  const int side = int(std::ceil(std::sqrt(double(count)))) + 1;
  std::size_t placed = 0;
  for (int k = 0; k < side * side && placed < count; ++k) {
    const float x = -2.6f + 5.2f * (float(k % side) + 0.5f) / float(side);
    const float y = -2.2f + 4.4f * (float(k / side) + 0.5f) / float(side);
    if (Eigen::Vector2f(x - float(room_stool_seat.x()), y - float(room_stool_seat.y())).norm() < 0.5f) continue;
    b.sphere({x, y, 0.3f + 0.2f * float(k % 3)}, 0.18f, rings, segments, paint);
    ++placed;
  }
  return b.build("procedural dense room");
}

}  // namespace genzi::test
