#include "genzi/scene/builtin_room.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "genzi/core/image.h"
#include "genzi/geometry/camera.h"
#include "genzi/render/renderer.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf.h"
#include "genzi/scene/sdf_build.h"
#include "test_paths.h"

namespace genzi::scene {
namespace {

const RoomAnchor& anchor_named(const std::string& name) {
  for (const RoomAnchor& a : builtin_room_anchors()) {
    if (a.name == name) return a;
  }
  throw std::runtime_error("no anchor " + name);
}

TEST(BuiltinRoom, IsDeterministicAndNamesEveryAnchorOnce) {
  const Scene a = make_builtin_room(), b = make_builtin_room();
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.faces, b.mesh.faces);
  std::set<std::string> names;
  for (const RoomAnchor& anchor : builtin_room_anchors()) names.insert(anchor.name);
  EXPECT_EQ(names, (std::set<std::string>{"bench_seat", "chair_seat", "bed_top", "stairs_step1", "stairs_step2",
                                          "stairs_step3", "stairs_step4", "floor_free", "landing"}));
  // World bounds: the 6 x 5 m floor (tiles 0.1 m thick) and 2.6 m walls, no ceiling above them.
  EXPECT_NEAR(a.world_bounds.min.z(), -0.1, 1e-6);
  EXPECT_NEAR(a.world_bounds.max.z(), 2.6, 1e-6);
  EXPECT_NEAR(a.world_bounds.max.x() - a.world_bounds.min.x(), 6.0, 1e-6);
  EXPECT_NEAR(a.world_bounds.max.y() - a.world_bounds.min.y(), 5.0, 1e-6);
}

TEST(BuiltinRoom, EveryAnchorLiesOnItsSurfaceAndFacesHorizontally) {
  const Scene room = make_builtin_room();
  const RayIndex index(room.mesh);
  for (const RoomAnchor& anchor : builtin_room_anchors()) {
    SCOPED_TRACE(anchor.name);
    EXPECT_DOUBLE_EQ(anchor.point.z(), anchor.height);
    EXPECT_NEAR(anchor.facing.norm(), 1.0, 1e-12);
    EXPECT_EQ(anchor.facing.z(), 0.0);
    const Eigen::Vector3f start = (anchor.point + Eigen::Vector3d(0, 0, 0.3)).cast<float>();
    const Hit hit = index.intersect(Ray{.origin = start, .direction = {0.f, 0.f, -1.f}});
    ASSERT_TRUE(hit.hit());
    EXPECT_NEAR(start.z() - hit.t, anchor.height, 1e-3);
    // The surface there is walkable: an upward-facing face.
    EXPECT_GT(hit.normal.normalized().z(), 0.99f);
  }
  EXPECT_DOUBLE_EQ(anchor_named("bench_seat").height, 0.45);
  EXPECT_DOUBLE_EQ(anchor_named("chair_seat").height, 0.45);
  EXPECT_DOUBLE_EQ(anchor_named("bed_top").height, 0.55);
  EXPECT_DOUBLE_EQ(anchor_named("stairs_step1").height, 0.17);
  EXPECT_DOUBLE_EQ(anchor_named("stairs_step4").height, 0.68);
  EXPECT_DOUBLE_EQ(anchor_named("landing").height, 0.68);
  EXPECT_DOUBLE_EQ(anchor_named("floor_free").height, 0.0);
}

TEST(BuiltinRoom, AnchorsHaveRoomForAPerson) {
  // Nothing of the room within 0.3 m sideways of an anchor at 1 m above its surface (a standing or seated torso),
  // except the chair's own backrest behind the chair anchor.
  const Scene room = make_builtin_room();
  const RayIndex index(room.mesh);
  for (const RoomAnchor& anchor : builtin_room_anchors()) {
    SCOPED_TRACE(anchor.name);
    const Eigen::Vector3f torso = (anchor.point + Eigen::Vector3d(0, 0, 1.0)).cast<float>();
    for (const Eigen::Vector3d& dir : {anchor.facing, Eigen::Vector3d(anchor.facing.y(), -anchor.facing.x(), 0),
                                      Eigen::Vector3d(-anchor.facing.y(), anchor.facing.x(), 0)}) {
      EXPECT_FALSE(index.occluded(Ray{.origin = torso, .direction = dir.cast<float>(), .tfar = 0.3f}));
    }
  }
}

TEST(BuiltinRoom, SdfIsNegativeInsideFurnitureAndTheFloorAndPositiveAbove) {
  const Scene room = make_builtin_room();
  const RayIndex index(room.mesh);
  const Eigen::Vector3d seat = anchor_named("bench_seat").point;
  const SdfGrid bench = build_sdf(index, seat, {1.8, 0.8, 0.6}, 0.02);
  EXPECT_LT(sample(bench, (seat - Eigen::Vector3d(0, 0, 0.025)).cast<float>()), 0.f);  // mid-slab
  EXPECT_NEAR(sample(bench, (seat + Eigen::Vector3d(0, 0, 0.05)).cast<float>()), 0.05f, 0.005f);
  // Under the bench, between its legs: free space, 5 cm below the slab's underside.
  EXPECT_NEAR(sample(bench, (seat - Eigen::Vector3d(0, 0, 0.10)).cast<float>()), 0.05f, 0.005f);

  const Eigen::Vector3d free = anchor_named("floor_free").point;
  const SdfGrid floor = build_sdf(index, free, {0.4, 0.4, 0.4}, 0.02);
  EXPECT_LT(sample(floor, (free - Eigen::Vector3d(0, 0, 0.05)).cast<float>()), 0.f);
  EXPECT_NEAR(sample(floor, (free + Eigen::Vector3d(0, 0, 0.1)).cast<float>()), 0.1f, 0.005f);

  const Eigen::Vector3d step = anchor_named("stairs_step2").point;
  const SdfGrid stairs = build_sdf(index, step, {0.6, 0.6, 0.6}, 0.02);
  EXPECT_LT(sample(stairs, (step - Eigen::Vector3d(0, 0, 0.1)).cast<float>()), 0.f);
  EXPECT_GT(sample(stairs, (step + Eigen::Vector3d(0, 0, 0.05)).cast<float>()), 0.f);
}

TEST(BuiltinRoom, RendersAsAFurnishedRoom) {
  const Scene room = make_builtin_room();
  const RayIndex index(room.mesh);
  const render::Renderer renderer(index, {render::Appearance::of_scene(room)});
  geometry::Camera camera;
  camera.eye = {3.6, -3.4, 3.3};
  camera.look_at = {-0.2, 0.2, 0.3};
  camera.width = camera.height = 256;
  render::RenderSettings settings;
  // From outside the room the near walls turn their backs to the camera: culled, they let the view in.
  settings.cull_faces = true;
  settings.point_light = render::PointLight{{0.f, 0.f, 2.4f}, {1.f, 1.f, 1.f}, 6.f};
  const render::RenderOutput out = renderer.render(camera, settings);

  double sum = 0.0, sum_sq = 0.0;
  for (const std::uint8_t v : out.rgb.data) {
    sum += v;
    sum_sq += double(v) * v;
  }
  const double n = double(out.rgb.data.size());
  const double stddev = std::sqrt(sum_sq / n - (sum / n) * (sum / n));
  EXPECT_GT(stddev, 20.0);
  // The room fills most of the frame from this corner view (the sky above the far walls is background).
  std::size_t covered = 0;
  for (const std::uint8_t m : out.mask.data) covered += m ? 1 : 0;
  EXPECT_GT(double(covered) / double(out.mask.data.size()), 0.7);
  write_image(genzi::test::scratch_dir("builtin_room") / "room.png", out.rgb);
}

}  // namespace
}  // namespace genzi::scene
