// The body poses template mode adds to the pose library (lift/synthetic_poses.h), posed on the generated stand-in
// body: each must look like what its name says, in the canonical frame (+y up, facing +z, the body's left on +x)
// and, for its anchor, after anchor_orientation.
#include <gtest/gtest.h>
#include <torch/types.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/body/vertex_joints.h"
#include "genzi/core/error.h"
#include "genzi/lift/placement.h"
#include "genzi/lift/synthetic_poses.h"

namespace genzi::lift {
namespace {

// SMPL-X joint ids.
constexpr int kPelvis = 0, kLeftHip = 1, kRightHip = 2, kLeftKnee = 4, kRightKnee = 5, kLeftAnkle = 7,
              kRightAnkle = 8, kNeck = 12, kHead = 15, kLeftShoulder = 16, kRightShoulder = 17, kLeftWrist = 20,
              kRightWrist = 21;

const body::BodyModel& standin() {
  static const body::BodyModel model(body::model_data_from_npz(body::make_standin_model(), "standin"),
                                     body::BodyModelOptions{.num_pca_comps = 12});
  return model;
}

Eigen::Vector3d joint(const PosedBody& body, int64_t index) { return body.joints.row(index).transpose(); }

PosedBody canonical(const std::string& pose) {
  return pose_body(standin(), pose, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
}

double lowest(const PosedBody& body, int axis) {
  double low = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& v : body.vertices) low = std::min(low, double(v[axis]));
  return low;
}

double extent(const PosedBody& body, const Eigen::Vector3d& axis) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector3f& v : body.vertices) {
    const double t = v.cast<double>().dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return hi - lo;
}

// Big toe (vertex joints 5 / 8) and heel (7 / 10) at one height: the foot is flat.
void expect_flat_foot(const PosedBody& body, int side, double tolerance = 0.03) {
  const int64_t toe = body::kFirstVertexJoint + 5 + 3 * side, heel = body::kFirstVertexJoint + 7 + 3 * side;
  EXPECT_NEAR(joint(body, toe).y(), joint(body, heel).y(), tolerance) << (side == 0 ? "left" : "right") << " foot";
}

TEST(PoseLibrary, KeepsTheBenchmarkPosesFirstAndAddsTemplatePosesAfter) {
  const auto poses = synthetic_poses();
  const char* benchmark[] = {"sit", "lie_back", "stand", "stand_stairs", "stand_high_step"};
  ASSERT_GE(poses.size(), 13u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(poses[i].name, benchmark[i]);
  std::set<std::string_view> names;
  for (const SyntheticPose& pose : poses) {
    SCOPED_TRACE(std::string(pose.name));
    EXPECT_TRUE(names.insert(pose.name).second);
    EXPECT_FALSE(pose.reference_joints.empty());
    for (double angle : pose.body_pose_flat()) {
      EXPECT_TRUE(std::isfinite(angle));
      EXPECT_LE(std::abs(angle), 2.5);  // no joint turned past anatomical reach
    }
  }
  for (const char* name : {"sit_floor", "recline", "lie_side", "lean", "crouch", "kneel", "reach_up", "walk"}) {
    EXPECT_NO_THROW(synthetic_pose(name)) << name;
  }
  EXPECT_EQ(synthetic_pose("lie_side").anchor, PoseAnchor::side);
  EXPECT_EQ(pose_anchor_name(PoseAnchor::side), "side");
}

TEST(PoseLibrary, SideAnchorLaysTheBodyOnItsRightSideHeadAlongTheDirection) {
  const Eigen::Vector3d direction(0, -2, 0.5);
  const Eigen::Matrix3d r = anchor_orientation(PoseAnchor::side, direction);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitZ()));   // the left side up
  EXPECT_TRUE((r * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitY()));  // the head along -y
  EXPECT_TRUE((r * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));   // up x direction
  EXPECT_THROW(anchor_orientation(PoseAnchor::side, Eigen::Vector3d(0, 0, -1)), Error);
}

TEST(PoseLibrary, KneelingRestsOnBothKneesWithAnUprightTrunk) {
  const PosedBody body = canonical("kneel");
  const double floor = lowest(body, 1);
  for (int knee : {kLeftKnee, kRightKnee}) {
    EXPECT_LT(joint(body, knee).y() - floor, 0.10) << "knee near the floor";
    EXPECT_NEAR(joint(body, knee).z(), joint(body, kPelvis).z(), 0.10) << "thigh vertical";
  }
  const double knees = 0.5 * (joint(body, kLeftKnee).y() + joint(body, kRightKnee).y());
  EXPECT_GT(joint(body, kPelvis).y() - knees, 0.40);
  EXPECT_LT(joint(body, kPelvis).y() - knees, 0.75);
  EXPECT_NEAR(joint(body, kNeck).z(), joint(body, kPelvis).z(), 0.10) << "trunk upright";
  for (int ankle : {kLeftAnkle, kRightAnkle}) {
    EXPECT_LT(joint(body, ankle).z(), joint(body, kPelvis).z() - 0.25) << "shins back along the floor";
    EXPECT_LT(joint(body, ankle).y() - floor, 0.15);
  }
  EXPECT_EQ(synthetic_pose("kneel").reference_joints, (std::vector<int>{kLeftKnee, kRightKnee}));
}

TEST(PoseLibrary, CrouchingKeepsThePelvisLowOverFlatFeet) {
  const PosedBody body = canonical("crouch");
  const double floor = lowest(body, 1);
  EXPECT_LT(joint(body, kPelvis).y() - floor, 0.50);
  EXPECT_GT(joint(body, kPelvis).y() - floor, 0.20);
  for (int side = 0; side < 2; ++side) {
    expect_flat_foot(body, side);
    EXPECT_GT(joint(body, kLeftKnee + side).z(), joint(body, kLeftAnkle + side).z()) << "knee ahead of the ankle";
    EXPECT_GT(joint(body, kLeftKnee + side).y(), joint(body, kLeftHip + side).y() - 0.05) << "thigh at or above level";
  }
  EXPECT_LT(joint(body, kNeck).y() - floor, 1.1);
}

TEST(PoseLibrary, ReachingUpRaisesBothWristsAboveTheHead) {
  const PosedBody body = canonical("reach_up");
  double top_of_head = -1;
  for (const Eigen::Vector3f& v : body.vertices) {
    if (std::abs(v.x()) < 0.1) top_of_head = std::max(top_of_head, double(v.y()));  // arms are off the midline
  }
  for (int wrist : {kLeftWrist, kRightWrist}) {
    EXPECT_GT(joint(body, wrist).y(), joint(body, kHead).y() + 0.25);
    EXPECT_GT(joint(body, wrist).y(), top_of_head);
  }
  EXPECT_GT(joint(body, kLeftWrist).x(), 0) << "the left arm stays on the left";
  EXPECT_LT(joint(body, kRightWrist).x(), 0);
  expect_flat_foot(body, 0);
  expect_flat_foot(body, 1);
}

TEST(PoseLibrary, WalkingPutsTheFeetApartFrontToBackWithArmsSwingingOpposite) {
  const PosedBody body = canonical("walk");
  const Eigen::Vector3d stride = joint(body, kLeftAnkle) - joint(body, kRightAnkle);
  EXPECT_GT(stride.z(), 0.30) << "the left foot ahead";
  EXPECT_LT(stride.z(), 0.80);
  EXPECT_NEAR(stride.y(), 0.0, 0.04) << "both feet down";
  EXPECT_GT(joint(body, kRightWrist).z(), joint(body, kLeftWrist).z() + 0.10) << "the right arm forward";
  // The front foot flat on the floor, the rear one pushing off: heel up, toes on the floor.
  const double floor = lowest(body, 1);
  expect_flat_foot(body, 0);
  const int64_t left_heel = body::kFirstVertexJoint + 7, right_toe = body::kFirstVertexJoint + 8,
                right_heel = body::kFirstVertexJoint + 10;
  EXPECT_LT(joint(body, left_heel).y() - floor, 0.02);
  EXPECT_LT(joint(body, right_toe).y() - floor, 0.02);
  EXPECT_GT(joint(body, right_heel).y() - joint(body, right_toe).y(), 0.02);
}

TEST(PoseLibrary, SittingOnTheFloorHasThePelvisLowAndTheLegsForward) {
  const PosedBody body = canonical("sit_floor");
  const double floor = lowest(body, 1);
  EXPECT_LT(joint(body, kPelvis).y() - floor, 0.20);
  for (int ankle : {kLeftAnkle, kRightAnkle}) {
    EXPECT_GT(joint(body, ankle).z() - joint(body, kPelvis).z(), 0.60) << "legs forward";
    EXPECT_LT(joint(body, ankle).y() - floor, 0.15) << "heels on the floor";
  }
  EXPECT_GT(joint(body, kNeck).y() - joint(body, kPelvis).y(), 0.40) << "trunk up";
}

TEST(PoseLibrary, RecliningLeansTheTrunkBackWithTheLegsForward) {
  const PosedBody body = canonical("recline");
  const Eigen::Vector3d trunk = joint(body, kNeck) - joint(body, kPelvis);
  const double lean_deg = std::atan2(-trunk.z(), trunk.y()) * 180 / std::numbers::pi;
  EXPECT_GT(lean_deg, 30);
  EXPECT_LT(lean_deg, 65);
  EXPECT_LT(joint(body, kPelvis).y() - lowest(body, 1), 0.20);
  EXPECT_GT(joint(body, kLeftAnkle).z() - joint(body, kPelvis).z(), 0.55);
}

TEST(PoseLibrary, LeaningBendsForwardWithTheHandsAtCounterHeight) {
  const PosedBody body = canonical("lean");
  const double floor = lowest(body, 1);
  EXPECT_GT(joint(body, kNeck).z() - joint(body, kPelvis).z(), 0.15) << "trunk forward";
  for (int wrist : {kLeftWrist, kRightWrist}) {
    EXPECT_GT(joint(body, wrist).y() - floor, 0.75);
    EXPECT_LT(joint(body, wrist).y() - floor, 1.10);
    EXPECT_GT(joint(body, wrist).z() - joint(body, kPelvis).z(), 0.30) << "hands forward";
  }
  EXPECT_GT(joint(body, kPelvis).z(), joint(body, kLeftAnkle).z()) << "feet a little back";
  expect_flat_foot(body, 0);
  expect_flat_foot(body, 1);
}

TEST(PoseLibrary, LyingOnTheSideIsFlatAlongTheWorldVertical) {
  const Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  const Eigen::Matrix3d r = anchor_orientation(PoseAnchor::side, direction);
  const PosedBody body = pose_body(standin(), "lie_side", r, Eigen::Vector3d::Zero());
  const double height = extent(body, Eigen::Vector3d::UnitZ());
  EXPECT_LT(height, 0.55);
  EXPECT_GT(extent(body, direction), 1.0);
  EXPECT_GT(joint(body, kHead).x() - joint(body, kPelvis).x(), 0.4) << "head towards the direction";
  EXPECT_GT(joint(body, kLeftHip).z(), joint(body, kRightHip).z() + 0.1) << "on the right side";
  EXPECT_GT(joint(body, kLeftShoulder).z(), joint(body, kRightShoulder).z() + 0.1);
  const Eigen::Vector3d front = r * Eigen::Vector3d::UnitZ();
  EXPECT_GT((joint(body, kLeftWrist) - joint(body, kPelvis)).dot(front), 0.15) << "arms in front";
  EXPECT_GT((joint(body, kLeftKnee) - joint(body, kPelvis)).dot(front), 0.15) << "knees drawn up in front";
}

// On flat ground the lowest vertex is the support point, so the reference joints' height above it must be inside
// the range placement (placement.h) accepts for the anchor.
TEST(PoseLibrary, ReferenceJointsSitAtTheAnchorsPlausibleHeightOnFlatGround) {
  for (const char* name : {"lie_back", "stand", "sit_floor", "recline", "lie_side", "lean", "crouch", "kneel",
                           "reach_up", "walk"}) {
    SCOPED_TRACE(name);
    const SyntheticPose& pose = synthetic_pose(name);
    const PosedBody body = pose_body(standin(), name, anchor_orientation(pose.anchor, Eigen::Vector3d::UnitX()),
                                     Eigen::Vector3d::Zero());
    double reference_z = 0;
    for (int j : pose.reference_joints) reference_z += joint(body, j).z() / double(pose.reference_joints.size());
    const double height = reference_z - lowest(body, 2);
    const auto [lo, hi] = pose.anchor == PoseAnchor::feet   ? std::pair{0.00, 0.30}
                          : pose.anchor == PoseAnchor::side ? std::pair{0.05, 0.35}
                                                            : std::pair{0.03, 0.30};
    EXPECT_GE(height, lo);
    EXPECT_LE(height, hi);
  }
}

}  // namespace
}  // namespace genzi::lift
