#pragma once
// The stand-in body's rest skeleton: SMPL-X's 55 joints in its order and tree (vertex_joints.h names them),
// placed for a 1.70 m adult in SMPL-X's canonical frame: metres, +y up, facing +z, the body's left on +x,
// T-pose with the arms straight out along x and the palms down, soles on y = kFloorY, pelvis at y = -0.35.
// The finger chains come from a per-finger layout (knuckle, direction, segment lengths) that the surface
// generator shares, so the joints sit on the axes of the fingers it builds.
#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

namespace genzi::body::standin {

inline constexpr int kJoints = 55;
inline constexpr double kFloorY = -1.28;   // soles
inline constexpr double kCrownY = 0.42;    // top of the head
inline constexpr double kStature = kCrownY - kFloorY;

// SMPL-X joint indices used by the generator (the full list is genzi::body::kJointNames).
enum Joint : int {
  kPelvis = 0, kLeftHip = 1, kRightHip = 2, kSpine1 = 3, kLeftKnee = 4, kRightKnee = 5, kSpine2 = 6,
  kLeftAnkle = 7, kRightAnkle = 8, kSpine3 = 9, kLeftFoot = 10, kRightFoot = 11, kNeck = 12,
  kLeftCollar = 13, kRightCollar = 14, kHead = 15, kLeftShoulder = 16, kRightShoulder = 17,
  kLeftElbow = 18, kRightElbow = 19, kLeftWrist = 20, kRightWrist = 21, kJaw = 22, kLeftEye = 23,
  kRightEye = 24, kLeftHandFirst = 25, kRightHandFirst = 40,
};

// The five digits in smplx's hand order (index, middle, pinky, ring, thumb): digit d of a hand owns the
// joints hand_first + 3 d + {0, 1, 2}.
enum Digit : int { kIndex = 0, kMiddle = 1, kPinky = 2, kRing = 3, kThumb = 4 };
inline constexpr int kDigits = 5;
int digit_joint(bool left, int digit, int segment);  // segment 0 (proximal) .. 2 (distal)

// One digit of the left hand; the right hand mirrors it in x.
struct DigitLayout {
  Eigen::Vector3d base;       // first joint (knuckle; the thumb's carpometacarpal joint)
  Eigen::Vector3d direction;  // unit, along the straight digit
  std::array<double, 3> length;  // joint to joint; the last ends at the skin of the tip
  std::array<double, 4> radius;  // at the three joints and at the tip
};
const std::array<DigitLayout, kDigits>& left_hand_layout();

// SMPL-X parents by joint index, -1 for the pelvis.
const std::array<int, kJoints>& joint_parents();

// Every joint of the body's left side with its right-side twin (24 pairs: legs, arms, eyes, fingers).
const std::vector<std::pair<int, int>>& left_right_pairs();
// left_joint itself, or its right twin.
int on_side(bool left, int left_joint);

struct RestSkeleton {
  std::array<Eigen::Vector3d, kJoints> joints;
  // Where each joint's bone ends: its child along a chain; for branching joints the child that continues
  // the chain (pelvis -> spine1, spine3 -> neck, wrist -> middle knuckle); for leaves a point on the skin
  // (crown, chin, finger and toe tips, a point in front of each eye).
  std::array<Eigen::Vector3d, kJoints> bone_ends;
};
const RestSkeleton& rest_skeleton();

// x -> -x, for mirroring the left side onto the right.
inline Eigen::Vector3d mirror_x(const Eigen::Vector3d& p) { return {-p.x(), p.y(), p.z()}; }

}  // namespace genzi::body::standin
