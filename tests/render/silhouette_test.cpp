#include "genzi/render/silhouette.h"

#include <gtest/gtest.h>

#include <cmath>

#include "genzi/core/error.h"
#include "genzi/scene/ray_index.h"
#include "procedural_scene.h"

namespace genzi::render {
namespace {

using genzi::scene::SceneBuilder;

int count_set(const Image8& mask) {
  int n = 0;
  for (auto v : mask.data) n += v != 0;
  return n;
}

TEST(Silhouette, CoversTheBodyAndHonoursOcclusion) {
  SceneBuilder body_builder;
  body_builder.sphere({0.f, 0.f, 0.f}, 0.5f, 24, 48, body_builder.material({0.5f, 0.5f, 0.5f}));
  const scene::Scene body = body_builder.build("body");
  SceneBuilder wall_builder;
  // A wall covering the left half of the view, between the camera and the sphere.
  wall_builder.quad({-3.f, -1.f, -3.f}, {0.f, -1.f, -3.f}, {0.f, -1.f, 3.f}, {-3.f, -1.f, 3.f}, wall_builder.material({1.f, 1.f, 1.f}));
  const scene::Scene wall = wall_builder.build("wall");
  const scene::RayIndex body_index(body.mesh), wall_index(wall.mesh);
  geometry::Camera camera;
  camera.eye = {0.0, -3.0, 0.0};
  camera.look_at = {0.0, 0.0, 0.0};
  camera.width = camera.height = 128;

  const Image8 free = render_silhouette(camera, body_index, nullptr, 4);
  // The sphere's disc: radius r / sqrt(d^2 - r^2) of the half-height tan(30 deg), in pixels.
  const double radius_px = 64.0 * (0.5 / std::sqrt(9.0 - 0.25)) / std::tan(M_PI / 6.0);
  EXPECT_NEAR(count_set(free), M_PI * radius_px * radius_px, 0.03 * M_PI * radius_px * radius_px);
  EXPECT_EQ(free.at(64, 64), 255);
  EXPECT_EQ(free.at(2, 2), 0);

  const Image8 hidden = render_silhouette(camera, body_index, &wall_index, 4);
  // The wall's edge x = 0 projects to the centre column: the disc's left half is hidden.
  EXPECT_EQ(hidden.at(55, 64), 0);
  EXPECT_EQ(hidden.at(73, 64), 255);
  EXPECT_EQ(free.at(55, 64), 255);
  EXPECT_NEAR(count_set(hidden), count_set(free) / 2, 0.06 * count_set(free));
}

RenderOutput flat_output(int size, std::uint8_t value, bool mask, float depth) {
  RenderOutput out{Image8(size, size, 3, value), Image8(size, size, 1, mask ? 255 : 0), ImageF(size, size, 1, mask ? depth : 0.f)};
  return out;
}

TEST(Composite, TheBodyWinsWhereItIsSetAndNotBehindTheScene) {
  RenderOutput scene = flat_output(4, 10, true, 2.f);
  RenderOutput body = flat_output(4, 200, true, 1.f);
  // Column 0: body in front of the scene. Column 1: body behind it. Column 2: no body. Column 3: no scene.
  for (int y = 0; y < 4; ++y) {
    body.depth.at(1, y) = 3.f;
    body.mask.at(2, y) = 0;
    body.depth.at(2, y) = 0.f;
    scene.mask.at(3, y) = 0;
    scene.depth.at(3, y) = 0.f;
  }
  body.depth.at(0, 0) = 2.f;  // equal depth: the body wins (<=)
  const RenderOutput out = composite(scene, body);
  for (int y = 0; y < 4; ++y) {
    EXPECT_EQ(out.rgb.at(0, y), 200);
    EXPECT_EQ(out.rgb.at(1, y), 10);
    EXPECT_EQ(out.rgb.at(2, y), 10);
    EXPECT_EQ(out.rgb.at(3, y), 200);
    EXPECT_EQ(out.depth.at(1, y), 2.f);
    EXPECT_EQ(out.depth.at(3, y), 1.f);
    for (int x = 0; x < 4; ++x) EXPECT_EQ(out.mask.at(x, y), 255);
  }
  EXPECT_THROW(composite(scene, flat_output(3, 0, true, 1.f)), Error);
}

TEST(Composite, BodyRenderedInPlainGreyOverAScene) {
  SceneBuilder scene_builder;
  scene_builder.quad({-3.f, 1.f, -3.f}, {3.f, 1.f, -3.f}, {3.f, 1.f, 3.f}, {-3.f, 1.f, 3.f}, scene_builder.material({0.9f, 0.1f, 0.1f}));
  const scene::Scene scene = scene_builder.build("backdrop");
  SceneBuilder body_builder;
  body_builder.box({-0.2f, -0.2f, -0.2f}, {0.2f, 0.2f, 0.2f}, -1);  // no material: the appearance's plain colour
  const scene::Scene body = body_builder.build("body");
  const scene::RayIndex scene_index(scene.mesh), body_index(body.mesh);
  geometry::Camera camera;
  camera.eye = {0.0, -2.0, 0.0};
  camera.look_at = {0.0, 0.0, 0.0};
  camera.width = camera.height = 64;
  RenderSettings settings;
  settings.no_lighting = true;
  settings.human_color = {0.5f, 0.5f, 0.5f};
  const RenderOutput out = render_with_body(Renderer(scene_index, {Appearance::of_scene(scene)}), body_index, camera, settings);
  EXPECT_EQ(out.rgb.at(32, 32, 0), 127);  // the grey body in the middle
  EXPECT_EQ(out.rgb.at(32, 32, 1), 127);
  EXPECT_EQ(out.rgb.at(2, 2, 0), 229);    // the red backdrop around it
  EXPECT_EQ(out.rgb.at(2, 2, 1), 25);
  EXPECT_NEAR(out.depth.at(32, 32), camera.depth({0.0, -0.2, 0.0}), 1e-4);  // the body's front face
  EXPECT_NEAR(out.depth.at(2, 2), camera.depth({0.0, 1.0, 0.0}), 1e-4);     // the backdrop

  // Lit, the body takes the human settings: a scene light above intensity 5 is capped for it.
  settings.no_lighting = false;
  settings.dir_light_intensity = 50.f;
  settings.human_color = {0.05f, 0.05f, 0.05f};
  const RenderOutput bright = render_with_body(Renderer(scene_index, {Appearance::of_scene(scene)}), body_index, camera, settings);
  // 0.05 / pi * 5 = 0.0796 -> 0.0796^(1/2.2) * 255 = 80 (the uncapped 50 would give 0.796 -> 230).
  EXPECT_NEAR(bright.rgb.at(32, 32, 0), 80, 2);
}

}  // namespace
}  // namespace genzi::render
