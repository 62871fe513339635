#include "genzi/render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "genzi/core/config.h"
#include "genzi/core/error.h"
#include "genzi/scene/ray_index.h"
#include "procedural_scene.h"

namespace genzi::render {
namespace {

using genzi::scene::SceneBuilder;

// A camera on the -y axis looking at the origin; the frame spans x, z in [-half, half] at y = 0.
geometry::Camera front_camera(double half = 1.0, int size = 64) {
  geometry::Camera camera;
  camera.eye = {0.0, -half / std::tan(M_PI / 6.0), 0.0};
  camera.look_at = {0.0, 0.0, 0.0};
  camera.up = {0.0, 0.0, 1.0};
  camera.width = camera.height = size;
  return camera;
}

Eigen::Vector3i pixel(const RenderOutput& out, int x, int y) {
  return {out.rgb.at(x, y, 0), out.rgb.at(x, y, 1), out.rgb.at(x, y, 2)};
}

TEST(Renderer, IsDeterministic) {
  const scene::Scene room = genzi::test::make_room();
  const scene::RayIndex index(room.mesh);
  const Renderer renderer(index, {Appearance::of_scene(room)});
  geometry::Camera camera;
  camera.eye = {2.0, -2.0, 1.4};
  camera.look_at = {0.0, 0.5, 0.6};
  camera.width = camera.height = 128;
  RenderSettings settings;
  settings.point_light = PointLight{{0.f, 0.f, 2.5f}, {1.f, 1.f, 1.f}, 5.f};
  settings.shadows = true;
  const RenderOutput a = renderer.render(camera, settings);
  const RenderOutput b = renderer.render(camera, settings);
  EXPECT_EQ(a.rgb.data, b.rgb.data);
  EXPECT_EQ(a.mask.data, b.mask.data);
  EXPECT_EQ(a.depth.data, b.depth.data);
  // Inside a closed room every pixel is covered.
  for (auto m : a.mask.data) ASSERT_EQ(m, 255);
}

TEST(Renderer, TexturedQuadShowsItsTextureInTheRightQuadrants) {
  // A 2 x 2 checker: top-left red, top-right green, bottom-left blue, bottom-right white. The quad fills the frame
  // exactly, with texture (0, 0) at its top-left corner; quadrant centres sit on texel centres.
  Image8 checker(2, 2, 3);
  const std::uint8_t colours[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  for (int k = 0; k < 4; ++k) {
    for (int c = 0; c < 3; ++c) checker.at(k % 2, k / 2, c) = colours[k][c];
  }
  SceneBuilder b;
  const int m = b.material({1.f, 1.f, 1.f}, b.texture(checker, "checker"));
  const Eigen::Vector2f uvs[4] = {{0.f, 1.f}, {1.f, 1.f}, {1.f, 0.f}, {0.f, 0.f}};
  b.quad({-1.f, 0.f, -1.f}, {1.f, 0.f, -1.f}, {1.f, 0.f, 1.f}, {-1.f, 0.f, 1.f}, m, uvs);  // faces -y, the camera
  const scene::Scene quad = b.build("checker quad");
  const scene::RayIndex index(quad.mesh);
  const Renderer renderer(index, {Appearance::of_scene(quad)});
  // 66 px with one sample at each pixel centre: pixels 16 and 49 sample u, v = 1/4 and 3/4, the texel centres.
  const geometry::Camera camera = front_camera(1.0, 66);

  RenderSettings flat;
  flat.no_lighting = true;
  flat.samples_per_pixel = 1;
  const RenderOutput out = renderer.render(camera, flat);
  auto expect_colour = [](const Eigen::Vector3i& got, const Eigen::Vector3i& want) {
    EXPECT_LE((got - want).cwiseAbs().maxCoeff(), 1) << got.transpose() << " vs " << want.transpose();
  };
  expect_colour(pixel(out, 16, 16), {255, 0, 0});
  expect_colour(pixel(out, 49, 16), {0, 255, 0});
  expect_colour(pixel(out, 16, 49), {0, 0, 255});
  expect_colour(pixel(out, 49, 49), {255, 255, 255});
  // Between texel centres the colours blend (bilinear): half way between red and green at the top.
  const Eigen::Vector3i blend = pixel(out, 32, 16);
  EXPECT_NEAR(blend.x(), 127, 4);
  EXPECT_NEAR(blend.y(), 127, 4);
  EXPECT_NEAR(out.depth.at(32, 32), camera.depth({0, 0, 0}), 1e-4);

  // Lit head-on with irradiance pi, a texel comes out as its decoded value re-encoded with pyrender's 1/2.2 gamma.
  RenderSettings lit;
  lit.dir_light_intensity = float(M_PI);
  lit.samples_per_pixel = 1;
  const RenderOutput shaded = renderer.render(camera, lit);
  expect_colour(pixel(shaded, 16, 16), {255, 0, 0});
  expect_colour(pixel(shaded, 49, 49), {255, 255, 255});
  // Texture values are decoded (sRGB) before lighting: the half-way blend of red and green is 0.5 in linear
  // light per channel, shown as 0.5^(1/2.2) = 0.73, brighter than the stored blend of 127.
  const Eigen::Vector3i lit_blend = pixel(shaded, 32, 16);
  EXPECT_NEAR(lit_blend.x(), 186, 4);
}

TEST(Renderer, LightingFollowsTheLights) {
  // Two grey quads: one facing the camera (left), one turned 75 degrees away from it (right, facing -x).
  SceneBuilder b;
  const int grey = b.material({0.5f, 0.5f, 0.5f});
  b.quad({-1.f, 0.f, -0.5f}, {-0.1f, 0.f, -0.5f}, {-0.1f, 0.f, 0.5f}, {-1.f, 0.f, 0.5f}, grey);
  const float c = std::cos(75.f * float(M_PI) / 180.f), s = std::sin(75.f * float(M_PI) / 180.f);
  const Eigen::Vector3f o(0.5f, 0.f, 0.f), half(0.6f * c, -0.6f * s, 0.f), up(0.f, 0.f, 0.5f);
  b.quad(o - half - up, o + half - up, o + half + up, o - half + up, grey);
  const scene::Scene scene = b.build("lighting");
  const scene::RayIndex index(scene.mesh);
  const Renderer renderer(index, {Appearance::of_scene(scene)});
  const geometry::Camera camera = front_camera(1.2, 96);
  const RenderSettings plain;
  const RenderOutput out = renderer.render(camera, plain);
  const auto uv_left = camera.project({-0.55, 0.0, 0.0}), uv_right = camera.project({0.5, 0.0, 0.0});
  const int head_on = pixel(out, int(uv_left.x()), int(uv_left.y())).x();
  const int grazing = pixel(out, int(uv_right.x()), int(uv_right.y())).x();
  EXPECT_GT(head_on, grazing + 40);
  // Head-on: 0.5 / pi * 5 = 0.796 linear -> 0.796^(1/2.2) * 255 = 230; at 75 degrees 0.206 -> 124.
  EXPECT_NEAR(head_on, 230, 2);
  EXPECT_NEAR(grazing, 124, 3);
  EXPECT_EQ(pixel(out, 2, 2), Eigen::Vector3i(127, 127, 127));  // background (0.5 grey, truncated)
  EXPECT_EQ(out.mask.at(2, 2), 0);
  EXPECT_EQ(out.depth.at(2, 2), 0.f);

  // A point light close in front of the grazing quad brightens it; flat shading ignores every light.
  RenderSettings with_point = plain;
  with_point.point_light = PointLight{{0.2f, -0.3f, 0.f}, {1.f, 1.f, 1.f}, 1.f};
  const RenderOutput lit = renderer.render(camera, with_point);
  EXPECT_GT(pixel(lit, int(uv_right.x()), int(uv_right.y())).x(), grazing + 20);
  RenderSettings flat = with_point;
  flat.no_lighting = true;
  const RenderOutput unlit = renderer.render(camera, flat);
  EXPECT_EQ(pixel(unlit, int(uv_left.x()), int(uv_left.y())), Eigen::Vector3i(127, 127, 127));
  EXPECT_EQ(pixel(unlit, int(uv_right.x()), int(uv_right.y())), Eigen::Vector3i(127, 127, 127));
}

TEST(Renderer, ShadowsDarkenWhatTheLightCannotReach) {
  // A floor lit by a point light straight above a small box: with shadows the floor beside the box, on the far
  // side from the light, goes dark; without shadows it is lit. The headlight is off to isolate the point light.
  SceneBuilder b;
  const int grey = b.material({0.6f, 0.6f, 0.6f});
  b.quad({-2.f, -2.f, 0.f}, {2.f, -2.f, 0.f}, {2.f, 2.f, 0.f}, {-2.f, 2.f, 0.f}, grey);
  b.box({-0.2f, -0.2f, 0.4f}, {0.2f, 0.2f, 0.6f}, grey);  // floating block
  const scene::Scene scene = b.build("shadow");
  const scene::RayIndex index(scene.mesh);
  const Renderer renderer(index, {Appearance::of_scene(scene)});
  geometry::Camera camera;
  camera.eye = {0.0, -3.0, 3.0};
  camera.look_at = {0.0, 0.0, 0.0};
  camera.width = camera.height = 96;
  RenderSettings settings;
  settings.dir_light_intensity = 0.f;
  settings.point_light = PointLight{{0.f, 0.f, 2.f}, {1.f, 1.f, 1.f}, 10.f};
  const RenderOutput open = renderer.render(camera, settings);
  settings.shadows = true;
  const RenderOutput shadowed = renderer.render(camera, settings);
  const auto under = camera.project({0.0, 0.0, 0.0});     // below the block: in its shadow
  const auto beside = camera.project({1.2, -1.2, 0.0});  // far from it: lit either way
  EXPECT_GT(pixel(open, int(under.x()), int(under.y())).x(), 100);
  EXPECT_EQ(pixel(shadowed, int(under.x()), int(under.y())).x(), 0);
  EXPECT_EQ(pixel(shadowed, int(beside.x()), int(beside.y())), pixel(open, int(beside.x()), int(beside.y())));

  // The headlight casts no shadow: a room lit only by it looks the same with shadows on (walls beside and behind
  // the camera would block a light at infinity).
  const scene::Scene room = genzi::test::make_room();
  const scene::RayIndex room_index(room.mesh);
  const Renderer room_renderer(room_index, {Appearance::of_scene(room)});
  geometry::Camera inside;
  inside.eye = {2.0, -2.0, 1.4};
  inside.look_at = {0.0, 0.5, 0.6};
  inside.width = inside.height = 64;
  RenderSettings headlight;
  const RenderOutput without = room_renderer.render(inside, headlight);
  headlight.shadows = true;
  EXPECT_EQ(room_renderer.render(inside, headlight).rgb.data, without.rgb.data);
}

TEST(Renderer, CullingDropsBackFacesAndDepthIsAlongTheViewAxis) {
  SceneBuilder b;
  const int red = b.material({1.f, 0.f, 0.f});
  const int blue = b.material({0.f, 0.f, 1.f});
  // A red quad facing away from the camera (normal +y) in front of a blue one facing it.
  b.quad({-1.f, 0.f, -1.f}, {-1.f, 0.f, 1.f}, {1.f, 0.f, 1.f}, {1.f, 0.f, -1.f}, red);
  b.quad({-2.f, 1.f, -2.f}, {2.f, 1.f, -2.f}, {2.f, 1.f, 2.f}, {-2.f, 1.f, 2.f}, blue);
  const scene::Scene scene = b.build("cull");
  const scene::RayIndex index(scene.mesh);
  const Renderer renderer(index, {Appearance::of_scene(scene)});
  const geometry::Camera camera = front_camera(1.5, 64);
  RenderSettings settings;
  settings.no_lighting = true;
  const RenderOutput both = renderer.render(camera, settings);
  EXPECT_EQ(pixel(both, 32, 32), Eigen::Vector3i(255, 0, 0));
  settings.cull_faces = true;
  const RenderOutput culled = renderer.render(camera, settings);
  EXPECT_EQ(pixel(culled, 32, 32), Eigen::Vector3i(0, 0, 255));
  // Depth is along the camera's -z axis, not the ray length: the same at the centre and off-centre.
  const double plane = camera.depth({0.0, 1.0, 0.0});
  EXPECT_NEAR(culled.depth.at(32, 32), plane, 1e-4);
  EXPECT_NEAR(culled.depth.at(5, 40), plane, 1e-4);
}

TEST(RenderSettings, ReadTheConfigAndRejectBadValues) {
  Config config = Config::defaults();
  const RenderSettings s = RenderSettings::from_config(config);
  EXPECT_EQ(s.samples_per_pixel, 4);
  EXPECT_FALSE(s.point_light.has_value());
  EXPECT_EQ(s.bg_color, Eigen::Vector4f(0.5f, 0.5f, 0.5f, 0.f));
  config.set("render.pt_light_position", "[1, 2, 3]");
  EXPECT_EQ(RenderSettings::from_config(config).point_light->position, Eigen::Vector3f(1, 2, 3));
  config.set("render.samples_per_pixel", "3");
  EXPECT_THROW(RenderSettings::from_config(config), Error);
  Config bg = Config::defaults();
  bg.set("render.bg_color", "[0.5, 0.5]");
  EXPECT_THROW(RenderSettings::from_config(bg), Error);
  EXPECT_EQ(untextured_human_settings(s).dir_light_intensity, 5.f);
}

}  // namespace
}  // namespace genzi::render
