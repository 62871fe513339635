#include "genzi/lift/synthetic_poses.h"

#include <cmath>
#include <string>

#include "genzi/core/error.h"

namespace genzi::lift {

namespace {

// SMPL-X joint ids (reference-spec §13.2).
enum Joint : int {
  kPelvis = 0, kLeftHip = 1, kRightHip = 2, kSpine1 = 3, kLeftKnee = 4, kRightKnee = 5, kSpine2 = 6,
  kLeftAnkle = 7, kRightAnkle = 8, kSpine3 = 9, kNeck = 12, kHead = 15, kLeftShoulder = 16,
  kRightShoulder = 17, kLeftElbow = 18, kRightElbow = 19,
};

using Pose = std::array<Eigen::Vector3d, body::kNumBodyJoints>;

Pose zero_pose() {
  Pose pose;
  pose.fill(Eigen::Vector3d::Zero());
  return pose;
}

void set(Pose& pose, int joint, double x, double y, double z) { pose[std::size_t(joint - 1)] = {x, y, z}; }

// Arms down from the T-pose, slightly bent forward at the elbows (left / right mirrored).
void arms_down(Pose& pose, double shoulder_down, double elbow_bend) {
  set(pose, kLeftShoulder, 0, 0, -shoulder_down);
  set(pose, kRightShoulder, 0, 0, shoulder_down);
  set(pose, kLeftElbow, 0, -elbow_bend, 0);
  set(pose, kRightElbow, 0, elbow_bend, 0);
}

SyntheticPose sitting() {
  Pose pose = zero_pose();
  // Thighs horizontal, shins vertical, so the feet stay flat with a neutral ankle.
  set(pose, kLeftHip, -1.50, 0, 0.10);
  set(pose, kRightHip, -1.50, 0, -0.10);
  set(pose, kLeftKnee, 1.50, 0, 0);
  set(pose, kRightKnee, 1.50, 0, 0);
  set(pose, kSpine1, 0.05, 0, 0);
  set(pose, kNeck, 0.10, 0, 0);
  // Hands resting on the thighs: upper arms down and a little forward, forearms forward.
  set(pose, kLeftShoulder, 0, -0.30, -1.20);
  set(pose, kRightShoulder, 0, 0.30, 1.20);
  set(pose, kLeftElbow, 0, -1.00, 0);
  set(pose, kRightElbow, 0, 1.00, 0);
  return {"sit", "sitting upright: hips and knees flexed about 86 degrees, feet flat, hands on the thighs",
          PoseAnchor::seat, {kPelvis}, pose};
}

SyntheticPose lying_on_back() {
  Pose pose = zero_pose();
  set(pose, kLeftHip, -0.05, 0, 0.05);
  set(pose, kRightHip, -0.05, 0, -0.05);
  set(pose, kLeftKnee, 0.10, 0, 0);
  set(pose, kRightKnee, 0.10, 0, 0);
  set(pose, kHead, 0.10, 0, 0);
  arms_down(pose, 1.30, 0.10);
  return {"lie_back", "lying on the back: legs nearly straight, arms along the body", PoseAnchor::back, {kPelvis}, pose};
}

SyntheticPose standing() {
  Pose pose = zero_pose();
  set(pose, kLeftHip, -0.03, 0, 0.02);
  set(pose, kRightHip, -0.03, 0, -0.02);
  set(pose, kLeftKnee, 0.05, 0, 0);
  set(pose, kRightKnee, 0.05, 0, 0);
  arms_down(pose, 1.20, 0.15);
  return {"stand", "standing relaxed, arms down", PoseAnchor::feet, {kLeftAnkle, kRightAnkle}, pose};
}

SyntheticPose standing_on_stairs() {
  Pose pose = zero_pose();
  // The left foot one step (about 17 cm) higher and about 32 cm ahead of the slightly extended right foot,
  // still flat: the hip, knee and ankle x angles sum to zero.
  set(pose, kLeftHip, -0.95, 0, 0.05);
  set(pose, kLeftKnee, 1.10, 0, 0);
  set(pose, kLeftAnkle, -0.15, 0, 0);
  set(pose, kRightHip, 0.05, 0, -0.02);
  set(pose, kRightKnee, 0.05, 0, 0);
  set(pose, kSpine1, 0.10, 0, 0);
  set(pose, kSpine2, 0.05, 0, 0);
  arms_down(pose, 1.20, 0.30);
  return {"stand_stairs", "standing on stairs: weight on the right foot, the left foot on the next step up",
          PoseAnchor::feet, {kRightAnkle}, pose};
}

SyntheticPose stepping_up_high() {
  Pose pose = zero_pose();
  // A tall step (about 37 cm up, the left ankle 50 cm ahead): thigh nearly level, the knee over the foot, the
  // foot flat (hip + knee + ankle x = 0), the trunk leaning into the climb.
  set(pose, kLeftHip, -1.45, 0, 0.05);
  set(pose, kLeftKnee, 1.15, 0, 0);
  set(pose, kLeftAnkle, 0.30, 0, 0);
  set(pose, kRightHip, 0.05, 0, -0.02);
  set(pose, kRightKnee, 0.05, 0, 0);
  set(pose, kSpine1, 0.20, 0, 0);
  set(pose, kSpine2, 0.10, 0, 0);
  arms_down(pose, 1.20, 0.40);
  return {"stand_high_step", "climbing a tall step: weight on the right foot, the left foot on the step above",
          PoseAnchor::feet, {kRightAnkle}, pose};
}

const std::vector<SyntheticPose>& library() {
  static const std::vector<SyntheticPose> poses = {sitting(), lying_on_back(), standing(), standing_on_stairs(),
                                                   stepping_up_high()};
  return poses;
}

}  // namespace

std::string_view pose_anchor_name(PoseAnchor anchor) {
  switch (anchor) {
    case PoseAnchor::seat: return "seat";
    case PoseAnchor::back: return "back";
    case PoseAnchor::feet: return "feet";
  }
  return "?";
}

std::vector<double> SyntheticPose::body_pose_flat() const {
  std::vector<double> flat;
  flat.reserve(body_pose.size() * 3);
  for (const Eigen::Vector3d& r : body_pose) flat.insert(flat.end(), {r.x(), r.y(), r.z()});
  return flat;
}

std::span<const SyntheticPose> synthetic_poses() { return library(); }

const SyntheticPose& synthetic_pose(std::string_view name) {
  std::string known;
  for (const SyntheticPose& pose : library()) {
    if (pose.name == name) return pose;
    known += (known.empty() ? "" : ", ") + std::string(pose.name);
  }
  throw Error("unknown synthetic pose", {.field = "pose", .value = std::string(name), .expected = known});
}

Eigen::Matrix3d anchor_orientation(PoseAnchor anchor, const Eigen::Vector3d& direction_world) {
  const Eigen::Vector3d up(0, 0, 1);
  Eigen::Vector3d horizontal = direction_world - direction_world.dot(up) * up;
  require(std::isfinite(horizontal.norm()) && horizontal.norm() > 1e-6, "an anchor direction must have a horizontal part",
          {.field = "direction", .expected = "a finite vector not parallel to +z"});
  horizontal.normalize();
  // Columns are the images of the canonical x, y (up) and z (facing) axes; x = y cross z keeps it proper.
  const Eigen::Vector3d canonical_y = anchor == PoseAnchor::back ? horizontal : up;
  const Eigen::Vector3d canonical_z = anchor == PoseAnchor::back ? up : horizontal;
  Eigen::Matrix3d rotation;
  rotation.col(0) = canonical_y.cross(canonical_z);
  rotation.col(1) = canonical_y;
  rotation.col(2) = canonical_z;
  return rotation;
}

}  // namespace genzi::lift
