#include "genzi/imagine/ascent_direction.h"

#include <gtest/gtest.h>

#include "genzi/scene/builtin_room.h"

namespace genzi::imagine {
namespace {

const scene::RoomAnchor& anchor(const std::string& name) {
  for (const scene::RoomAnchor& a : scene::builtin_room_anchors())
    if (a.name == name) return a;
  throw std::runtime_error("no anchor " + name);
}

TEST(AscentDirection, PointsUpTheStairsOfTheBuiltInRoom) {
  const scene::Scene room = scene::make_builtin_room();
  const scene::RayIndex index(room.mesh);
  for (const char* step : {"stairs_step1", "stairs_step2"}) {
    const scene::RoomAnchor& a = anchor(step);
    const std::optional<Eigen::Vector3d> up = ascent_direction(index, a.point);
    ASSERT_TRUE(up.has_value()) << step;
    EXPECT_GT(up->dot(a.facing), 0.9) << step << ": " << up->transpose() << " vs " << a.facing.transpose();
    EXPECT_DOUBLE_EQ(up->z(), 0.0);
  }
}

TEST(AscentDirection, FlatFloorAndSeatsHaveNone) {
  const scene::Scene room = scene::make_builtin_room();
  const scene::RayIndex index(room.mesh);
  EXPECT_FALSE(ascent_direction(index, anchor("floor_free").point).has_value());
  EXPECT_FALSE(ascent_direction(index, anchor("bed_top").point).has_value());
}

}  // namespace
}  // namespace genzi::imagine
