#pragma once
// Hand-set SMPL-X body poses: the lifting benchmark's ground truth (bench/lift: sitting, lying on the back,
// standing, and standing on stairs with one foot a step higher, a normal step and a tall one) and the bodies of
// template mode's interaction templates (imagine/interaction_templates.h: sitting on the floor, reclining, lying
// on the side, leaning, crouching, kneeling, reaching up, walking). Each pose says how it rests on the scene (its
// anchor rule) so it can be placed contact-correct (placement.h).
//
// Sign conventions, in SMPL-X's canonical frame (+y up, facing +z, the body's left on +x), checked against the
// stand-in body's joint positions in tests/lift/synthetic_test.cpp and consistent with the angle prior's sign
// table (reference-spec §6.5 item 8): hip flexion (thigh forward) is negative x, knee flexion (shin back) is
// positive x, bringing the left arm down from the T-pose is negative z at the left shoulder (positive z on the
// right), and bending the left elbow forward is negative y (positive y on the right).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <span>
#include <string_view>
#include <vector>

#include "genzi/body/vertex_joints.h"

namespace genzi::lift {

// Which part of the body rests on the anchor point's surface, and how the body is turned there.
enum class PoseAnchor {
  seat,  // upright; the buttocks on a seat, the pelvis joint above the point; faces the anchor direction
  back,  // on the back; the pelvis above the point, the head towards the anchor direction
  feet,  // upright; the reference joints' mean above the point (the ankles, or the knees when kneeling: whatever
         // carries the weight on the floor or step); faces the anchor direction
  side,  // on the right side, the body's left up; the pelvis above the point, the head towards the anchor
         // direction, the front facing cross(up, direction): to the left of the head direction seen from above
};
std::string_view pose_anchor_name(PoseAnchor anchor);  // "seat" | "back" | "feet" | "side"

struct SyntheticPose {
  std::string_view name;
  std::string_view description;
  PoseAnchor anchor = PoseAnchor::feet;
  // The joints whose mean horizontal position goes over the anchor point (SMPL-X joint ids).
  std::vector<int> reference_joints;
  std::array<Eigen::Vector3d, body::kNumBodyJoints> body_pose{};  // axis-angle of joints 1..21 (SMPL-X order)

  std::vector<double> body_pose_flat() const;  // the 63 numbers, joint 1 first
};

// sit, lie_back, stand, stand_stairs, stand_high_step first, in that order (the lifting benchmark's), then
// sit_floor, recline, lie_side, lean, crouch, kneel, reach_up, walk.
std::span<const SyntheticPose> synthetic_poses();
// Throws genzi::Error (field "pose") for an unknown name.
const SyntheticPose& synthetic_pose(std::string_view name);

// The global orientation that turns the canonical body into the world (+z up) for an anchor: `direction` is the
// facing (seat, feet) or the head's direction (back, side). Only its horizontal part counts; throws genzi::Error when
// that part is (nearly) zero.
Eigen::Matrix3d anchor_orientation(PoseAnchor anchor, const Eigen::Vector3d& direction_world);

}  // namespace genzi::lift
