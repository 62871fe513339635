// Placing library poses on the built-in room: the checks a placement passes, support ordering, and the errors
// for a point with nothing under it.
#include "genzi/lift/placement.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"

namespace genzi::lift {
namespace {

const body::BodyModel& standin() {
  static const body::BodyModel model(body::model_data_from_npz(body::make_standin_model(), "stand-in"), {});
  return model;
}

const scene::RoomAnchor& anchor(const std::string& name) {
  for (const scene::RoomAnchor& a : scene::builtin_room_anchors())
    if (a.name == name) return a;
  throw Error("no such anchor", {.value = name});
}

// A small SDF around an anchor (3 x 3 x 2.2 m at 3 cm), built once per anchor.
const scene::SdfGrid& sdf_at(const std::string& anchor_name) {
  static const scene::Scene room = scene::make_builtin_room();
  static const scene::RayIndex index(room.mesh);
  static std::map<std::string, scene::SdfGrid> grids;
  auto found = grids.find(anchor_name);
  if (found == grids.end())
    found = grids.emplace(anchor_name, scene::build_sdf(index, anchor(anchor_name).point, {3.0, 3.0, 2.2}, 0.03))
                .first;
  return found->second;
}

void expect_contact_correct(const Placement& p, const scene::SdfGrid& sdf, PoseAnchor pose_anchor) {
  EXPECT_GE(p.metrics.non_collision, 0.99);
  EXPECT_EQ(p.metrics.contact, 1.0);
  EXPECT_NEAR(p.metrics.min_psi, -kPlacementContactDepth, 0.0002);
  const auto [lo, hi] = anchor_height_range(pose_anchor);
  EXPECT_GE(p.anchor_height, lo);
  EXPECT_LE(p.anchor_height, hi);
  EXPECT_GT(p.support, 0.0);
  EXPECT_DOUBLE_EQ(p.support, support_fraction(sdf, p.body.vertices));
  EXPECT_NEAR(p.direction.norm(), 1.0, 1e-12);
  EXPECT_EQ(p.direction.z(), 0.0);
}

// Lying, best first: support never increases down the list, and equal support goes to the smaller turn.
void expect_ordered_by_support(const std::vector<Placement>& placements) {
  for (std::size_t i = 1; i < placements.size(); ++i) {
    EXPECT_GE(placements[i - 1].support, placements[i].support) << i;
    if (placements[i - 1].support == placements[i].support) {
      EXPECT_LE(std::abs(placements[i - 1].yaw_from_hint_deg), std::abs(placements[i].yaw_from_hint_deg));
    }
  }
}

// Upright, best first: the turn from the hint never decreases, and equal turns go to the better support.
void expect_ordered_by_turn(const std::vector<Placement>& placements) {
  for (std::size_t i = 1; i < placements.size(); ++i) {
    const double before = std::abs(placements[i - 1].yaw_from_hint_deg), after = std::abs(placements[i].yaw_from_hint_deg);
    EXPECT_LE(before, after) << i;
    if (before == after) {
      EXPECT_GE(placements[i - 1].support, placements[i].support) << i;
    }
  }
}

Eigen::Vector3d turned(const Eigen::Vector3d& hint, double yaw_deg) {
  return Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()) * hint;
}

TEST(Placement, SitsOnTheBenchFacingTheHint) {
  const scene::RoomAnchor& bench = anchor("bench_seat");
  const Placement p = place_pose(standin(), "sit", sdf_at("bench_seat"), bench.point, bench.facing, 0, "bench");
  expect_contact_correct(p, sdf_at("bench_seat"), PoseAnchor::seat);
  EXPECT_TRUE(p.direction.isApprox(bench.facing));
  EXPECT_EQ(p.yaw_from_hint_deg, 0.0);
  // The pelvis joint (the sitting pose's reference) right over the point, above the seat.
  const Eigen::Vector3d pelvis = p.body.joints.row(0).transpose();
  EXPECT_NEAR(pelvis.x(), bench.point.x(), 1e-6);
  EXPECT_NEAR(pelvis.y(), bench.point.y(), 1e-6);
  EXPECT_GT(pelvis.z(), bench.point.z());
  EXPECT_TRUE(p.body.orientation.isApprox(anchor_orientation(PoseAnchor::seat, bench.facing)));
}

TEST(Placement, ChoosesEveryYawThatFitsTheBenchFacingTheHintFirst) {
  const scene::RoomAnchor& bench = anchor("bench_seat");
  const std::vector<Placement> placements =
      choose_placements(standin(), "sit", sdf_at("bench_seat"), bench.point, bench.facing, 0, "bench");
  ASSERT_GE(placements.size(), 2u);
  expect_ordered_by_turn(placements);
  for (const Placement& p : placements) {
    SCOPED_TRACE(p.yaw_from_hint_deg);
    expect_contact_correct(p, sdf_at("bench_seat"), PoseAnchor::seat);
    EXPECT_NE(std::find(kPlacementYawsDeg.begin(), kPlacementYawsDeg.end(), p.yaw_from_hint_deg),
              kPlacementYawsDeg.end());
    EXPECT_TRUE(p.direction.isApprox(turned(bench.facing, p.yaw_from_hint_deg), 1e-9));
  }
}

TEST(Placement, LiesAlongTheBedRatherThanAcrossIt) {
  const scene::RoomAnchor& bed = anchor("bed_top");
  // Head towards the headboard (-x); the bed is 2 m along x and 1.4 m across.
  const Eigen::Vector3d head = -bed.facing;
  const std::vector<Placement> placements =
      choose_placements(standin(), "lie_back", sdf_at("bed_top"), bed.point, head, 0, "bed");
  ASSERT_FALSE(placements.empty());
  expect_ordered_by_support(placements);
  for (const Placement& p : placements) expect_contact_correct(p, sdf_at("bed_top"), PoseAnchor::back);
  EXPECT_GT(std::abs(placements.front().direction.x()), 0.99) << "lying along the bed";
  EXPECT_EQ(placements.front().yaw_from_hint_deg, 0.0) << "of the two ways along, the hint";
  // Across the bed the legs and the head hang past its edges: less of the body is supported.
  const auto across = std::find_if(placements.begin(), placements.end(),
                                   [](const Placement& p) { return std::abs(p.direction.y()) > 0.99; });
  ASSERT_NE(across, placements.end()) << "lying across the bed still places";
  EXPECT_LT(across->support, placements.front().support - 0.05);
}

TEST(Placement, StandsOnTheFreeFloorEveryWay) {
  const scene::RoomAnchor& floor = anchor("floor_free");
  const std::vector<Placement> placements =
      choose_placements(standin(), "stand", sdf_at("floor_free"), floor.point, floor.facing, 0, "floor");
  ASSERT_EQ(placements.size(), kPlacementYawsDeg.size());
  expect_ordered_by_turn(placements);
  for (const Placement& p : placements) {
    expect_contact_correct(p, sdf_at("floor_free"), PoseAnchor::feet);
    EXPECT_LT(p.anchor_height, 0.15) << "the ankles just above the floor";
  }
}

TEST(Placement, SetbackMovesTheReferenceJointsAgainstTheDirection) {
  const scene::RoomAnchor& floor = anchor("floor_free");
  const Placement p = place_pose(standin(), "stand", sdf_at("floor_free"), floor.point, floor.facing, 0.1, "floor");
  const Eigen::Vector3d ankles = 0.5 * (p.body.joints.row(7) + p.body.joints.row(8)).transpose();
  EXPECT_NEAR(ankles.x(), floor.point.x() - 0.1 * floor.facing.x(), 1e-6);
  EXPECT_NEAR(ankles.y(), floor.point.y() - 0.1 * floor.facing.y(), 1e-6);
}

TEST(Placement, APointInMidAirThrowsSayingNothingSupportsIt) {
  const scene::RoomAnchor& floor = anchor("floor_free");
  const Eigen::Vector3d mid_air = floor.point + Eigen::Vector3d(0, 0, 0.8);
  try {
    place_pose(standin(), "stand", sdf_at("floor_free"), mid_air, floor.facing, 0, "template stand");
    FAIL() << "placed in mid-air";
  } catch (const Error& e) {
    EXPECT_NE(e.message().find("nothing supports"), std::string::npos) << e.what();
    EXPECT_EQ(e.context().field, "template stand");
  }
  try {
    choose_placements(standin(), "stand", sdf_at("floor_free"), mid_air, floor.facing, 0, "template stand");
    FAIL() << "placed in mid-air";
  } catch (const Error& e) {
    EXPECT_NE(e.message().find("fits no direction"), std::string::npos) << e.what();
    EXPECT_NE(e.context().value.find("nothing supports"), std::string::npos) << e.what();
    EXPECT_EQ(e.context().field, "template stand");
  }
}

TEST(Placement, SupportCountsVerticesTouchingASurfaceOrRightAboveOne) {
  const scene::RoomAnchor& floor = anchor("floor_free");
  const Eigen::Vector3f on_floor = floor.point.cast<float>() + Eigen::Vector3f(0, 0, 0.01f);
  const std::vector<Eigen::Vector3f> vertices = {on_floor, on_floor + Eigen::Vector3f(0, 0, 0.3f),
                                                 on_floor + Eigen::Vector3f(0, 0, 0.5f),
                                                 on_floor + Eigen::Vector3f(0, 0, 1.0f)};
  EXPECT_DOUBLE_EQ(support_fraction(sdf_at("floor_free"), vertices), 0.5);
  EXPECT_EQ(support_fraction(sdf_at("floor_free"), {}), 0.0);
}

TEST(Placement, ADirectionWithoutHorizontalPartThrows) {
  const scene::RoomAnchor& floor = anchor("floor_free");
  EXPECT_THROW(place_pose(standin(), "stand", sdf_at("floor_free"), floor.point, Eigen::Vector3d::UnitZ(), 0, "up"),
               Error);
  EXPECT_THROW(choose_placements(standin(), "stand", sdf_at("floor_free"), floor.point, Eigen::Vector3d::UnitZ(), 0,
                                 "up"),
               Error);
}

}  // namespace
}  // namespace genzi::lift
