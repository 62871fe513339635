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

// Template mode's poses (interaction_templates.h). Feet stay flat where they carry weight: the hip, knee and
// ankle x angles sum to zero.

SyntheticPose sitting_on_floor() {
  Pose pose = zero_pose();
  // Legs forward along the floor, apart, the knees a little raised (thighs rising, shins falling back to the
  // ankles at hip height, so the buttocks and the heels share the floor); the trunk upright.
  set(pose, kLeftHip, -1.75, 0, 0.15);
  set(pose, kRightHip, -1.75, 0, -0.15);
  set(pose, kLeftKnee, 0.35, 0, 0);
  set(pose, kRightKnee, 0.35, 0, 0);
  set(pose, kSpine1, 0.10, 0, 0);
  set(pose, kSpine2, 0.05, 0, 0);
  // Hands resting on the thighs.
  set(pose, kLeftShoulder, 0, -0.45, -1.10);
  set(pose, kRightShoulder, 0, 0.45, 1.10);
  set(pose, kLeftElbow, 0, -0.60, 0);
  set(pose, kRightElbow, 0, 0.60, 0);
  return {"sit_floor", "sitting on the floor: legs forward along it, knees slightly bent, hands on the thighs",
          PoseAnchor::seat, {kPelvis}, pose};
}

SyntheticPose reclining() {
  Pose pose = zero_pose();
  // As in a bathtub: the trunk leant back about 45 degrees against the tub's end, legs forward, knees up a bit.
  set(pose, kLeftHip, -1.75, 0, 0.10);
  set(pose, kRightHip, -1.75, 0, -0.10);
  set(pose, kLeftKnee, 0.40, 0, 0);
  set(pose, kRightKnee, 0.40, 0, 0);
  set(pose, kSpine1, -0.40, 0, 0);
  set(pose, kSpine2, -0.30, 0, 0);
  set(pose, kSpine3, -0.25, 0, 0);
  set(pose, kNeck, 0.45, 0, 0);
  set(pose, kHead, 0.20, 0, 0);
  arms_down(pose, 1.20, 0.40);
  return {"recline", "reclining: the trunk leant back about 45 degrees, legs forward, arms at the sides",
          PoseAnchor::seat, {kPelvis}, pose};
}

SyntheticPose lying_on_side() {
  Pose pose = zero_pose();
  // The stable side-lying pose: hips and knees flexed, the upper leg a little ahead, both arms forward.
  set(pose, kLeftHip, -0.80, 0, -0.05);
  set(pose, kRightHip, -0.50, 0, 0.05);
  set(pose, kLeftKnee, 1.00, 0, 0);
  set(pose, kRightKnee, 0.80, 0, 0);
  set(pose, kSpine1, 0.10, 0, 0);
  set(pose, kSpine2, 0.05, 0, 0);
  set(pose, kNeck, 0.10, 0, 0);
  // Upper arms forward at shoulder height, forearms folded in front of the chest.
  set(pose, kLeftShoulder, 0, -1.45, -0.30);
  set(pose, kRightShoulder, 0, 1.45, 0.30);
  set(pose, kLeftElbow, 0, -0.75, 0);
  set(pose, kRightElbow, 0, 0.75, 0);
  return {"lie_side", "lying on the right side: hips and knees bent, arms folded in front", PoseAnchor::side,
          {kPelvis}, pose};
}

SyntheticPose leaning_forward() {
  Pose pose = zero_pose();
  // The feet a little behind the hips, the trunk bent forward about 30 degrees, the hands forward at counter
  // height (about 0.9 m) where a counter or rail would be.
  set(pose, kLeftHip, 0.20, 0, 0.03);
  set(pose, kRightHip, 0.20, 0, -0.03);
  set(pose, kLeftAnkle, -0.20, 0, 0);
  set(pose, kRightAnkle, -0.25, 0, 0);
  set(pose, kSpine1, 0.35, 0, 0);
  set(pose, kSpine2, 0.20, 0, 0);
  set(pose, kSpine3, 0.15, 0, 0);
  set(pose, kNeck, -0.35, 0, 0);
  set(pose, kLeftShoulder, 0, -1.00, -0.75);
  set(pose, kRightShoulder, 0, 1.00, 0.75);
  set(pose, kLeftElbow, 0, -0.40, 0);
  set(pose, kRightElbow, 0, 0.40, 0);
  return {"lean", "standing leaning forward on both hands at counter height, the feet a little back",
          PoseAnchor::feet, {kLeftAnkle, kRightAnkle}, pose};
}

SyntheticPose crouching() {
  Pose pose = zero_pose();
  // A deep squat on flat feet: thighs above horizontal, knees ahead of the ankles, the trunk forward over the
  // feet for balance, forearms over the knees.
  set(pose, kLeftHip, -2.00, 0, 0.20);
  set(pose, kRightHip, -2.00, 0, -0.20);
  set(pose, kLeftKnee, 2.40, 0, 0);
  set(pose, kRightKnee, 2.40, 0, 0);
  set(pose, kLeftAnkle, -0.40, 0, 0);
  set(pose, kRightAnkle, -0.40, 0, 0);
  set(pose, kSpine1, 0.30, 0, 0);
  set(pose, kSpine2, 0.15, 0, 0);
  set(pose, kNeck, -0.20, 0, 0);
  set(pose, kLeftShoulder, 0, -0.60, -1.00);
  set(pose, kRightShoulder, 0, 0.60, 1.00);
  set(pose, kLeftElbow, 0, -0.40, 0);
  set(pose, kRightElbow, 0, 0.40, 0);
  return {"crouch", "crouching in a deep squat on flat feet, forearms over the knees", PoseAnchor::feet,
          {kLeftAnkle, kRightAnkle}, pose};
}

SyntheticPose kneeling() {
  Pose pose = zero_pose();
  // Upright on both knees: thighs vertical, shins flat on the floor behind, the feet pointing back and down with
  // the toes on the floor.
  set(pose, kLeftHip, 0, 0, 0.05);
  set(pose, kRightHip, 0, 0, -0.05);
  set(pose, kLeftKnee, 1.57, 0, 0);
  set(pose, kRightKnee, 1.57, 0, 0);
  set(pose, kLeftAnkle, 1.10, 0, 0);
  set(pose, kRightAnkle, 1.10, 0, 0);
  arms_down(pose, 1.20, 0.30);
  // The weight is on the knees, so they are the reference joints over the point.
  return {"kneel", "kneeling upright on both knees, shins on the floor, arms down", PoseAnchor::feet,
          {kLeftKnee, kRightKnee}, pose};
}

SyntheticPose reaching_up() {
  Pose pose = zero_pose();
  set(pose, kLeftHip, -0.03, 0, 0.03);
  set(pose, kRightHip, -0.03, 0, -0.03);
  set(pose, kSpine2, -0.05, 0, 0);
  set(pose, kNeck, -0.20, 0, 0);
  // Both arms raised above the head from the T-pose and a little forward, elbows nearly straight.
  set(pose, kLeftShoulder, 0, -0.30, 1.25);
  set(pose, kRightShoulder, 0, 0.30, -1.25);
  set(pose, kLeftElbow, 0, -0.15, 0);
  set(pose, kRightElbow, 0, 0.15, 0);
  return {"reach_up", "standing, reaching up with both arms above the head", PoseAnchor::feet,
          {kLeftAnkle, kRightAnkle}, pose};
}

SyntheticPose walking() {
  Pose pose = zero_pose();
  // Mid-stride with both feet down: the left leg forward, the right back, arms swinging the other way.
  set(pose, kLeftHip, -0.35, 0, 0.02);
  set(pose, kLeftKnee, 0.10, 0, 0);
  set(pose, kLeftAnkle, 0.25, 0, 0);
  // The rear foot pushing off: its heel a little up (hip + knee + ankle x > 0), the toes down.
  set(pose, kRightHip, 0.30, 0, -0.02);
  set(pose, kRightKnee, 0.05, 0, 0);
  set(pose, kRightAnkle, -0.22, 0, 0);
  set(pose, kSpine1, 0.05, 0, 0);
  set(pose, kLeftShoulder, 0, 0.25, -1.25);    // left arm back
  set(pose, kRightShoulder, 0, 0.25, 1.25);    // right arm forward
  set(pose, kLeftElbow, 0, -0.20, 0);
  set(pose, kRightElbow, 0, 0.40, 0);
  return {"walk", "walking mid-stride: the left foot ahead, the right behind, arms swinging opposite",
          PoseAnchor::feet, {kLeftAnkle, kRightAnkle}, pose};
}

const std::vector<SyntheticPose>& library() {
  // The benchmark's five first, in their order; template mode's after.
  static const std::vector<SyntheticPose> poses = {
      sitting(),   lying_on_back(), standing(), standing_on_stairs(), stepping_up_high(), sitting_on_floor(),
      reclining(), lying_on_side(), leaning_forward(), crouching(), kneeling(), reaching_up(), walking()};
  return poses;
}

}  // namespace

std::string_view pose_anchor_name(PoseAnchor anchor) {
  switch (anchor) {
    case PoseAnchor::seat: return "seat";
    case PoseAnchor::back: return "back";
    case PoseAnchor::feet: return "feet";
    case PoseAnchor::side: return "side";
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
  // Columns are the images of the canonical x (left), y (up) and z (facing) axes; x = y cross z keeps it proper.
  Eigen::Matrix3d rotation;
  switch (anchor) {
    case PoseAnchor::seat:
    case PoseAnchor::feet:
      rotation.col(1) = up;
      rotation.col(2) = horizontal;
      rotation.col(0) = up.cross(horizontal);
      break;
    case PoseAnchor::back:
      rotation.col(1) = horizontal;
      rotation.col(2) = up;
      rotation.col(0) = horizontal.cross(up);
      break;
    case PoseAnchor::side:
      rotation.col(0) = up;  // lying on the right side: the left up
      rotation.col(1) = horizontal;
      rotation.col(2) = up.cross(horizontal);
      break;
  }
  return rotation;
}

}  // namespace genzi::lift
