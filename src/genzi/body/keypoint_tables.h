#pragma once
// 2D keypoint layouts and their SMPL-X counterparts, plus the reference's fitting correspondences.
//
// A keypoint's counterpart is an index into the 127 SMPL-X output joints (kJointNames, vertex_joints.h):
// a kinematic joint (0..54), an extra vertex joint (55..75: nose, eyes, ears, toes, heels, fingertips) or a
// face landmark (76..126), or kNoJoint when SMPL-X has no such point. These are semantic matches by name;
// detector hips, shoulders and necks sit somewhat off the SMPL-X joint centres, which a fit's robust loss
// absorbs.
//
// Keypoints without a counterpart:
//   Halpe-26 / Halpe-68: 17 Head (the top of the head; SMPL-X's head joint is inside the skull).
//   COCO-17: none.
//   COCO-WholeBody-133: the 17 face-contour points (face 0..16, keypoints 23..39); SMPL-X's contour is
//   dynamic (use_face_contour) and not among the 127 joints.
// Hands (21 points: wrist, then thumb, index, middle, ring, pinky, 4 each from the base to the tip) map the
// wrist to the SMPL-X wrist, points 1-3 of each finger to its three MANO joints and point 4 to the fingertip
// vertex joint, as SMPLify-X does. The 68 face points are the iBUG-68 layout; SMPL-X's 51 landmarks are its
// points 17..67 in order.
#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace genzi::body {

inline constexpr int64_t kNoJoint = -1;

struct Keypoint {
  std::string_view name;  // the layout's own name for the point
  int64_t smplx_joint;    // index into kJointNames, or kNoJoint
};

struct KeypointLayout {
  std::string_view name;  // "coco17" | "halpe26" | "halpe68" | "coco_wholebody133"
  std::span<const Keypoint> keypoints;
};

// COCO-17: nose, eyes, ears, shoulders, elbows, wrists, hips, knees, ankles.
extern const std::array<Keypoint, 17> kCoco17Keypoints;
// Halpe-26 (AlphaPose, spec §5.3): COCO-17, then Head, Neck, Hip, big toes, small toes, heels.
extern const std::array<Keypoint, 26> kHalpe26Keypoints;
// Halpe-68 without face, the reference's AlphaPose model: Halpe-26, left hand 26..46, right hand 47..67.
extern const std::array<Keypoint, 68> kHalpe68Keypoints;
// COCO-WholeBody-133: body 0..16 (COCO-17), feet 17..22, face 23..90, left hand 91..111, right hand 112..132.
extern const std::array<Keypoint, 133> kCocoWholeBody133Keypoints;

// All four layouts, and one by name (throws genzi::Error for an unknown name).
std::span<const KeypointLayout> keypoint_layouts();
const KeypointLayout& keypoint_layout(std::string_view name);

// The reference's SMPL-X <-> Halpe correspondences used for 2D fitting (spec §5.4), in its order. They are not
// the semantic map above: the head joint is fitted to the nose and the foot joints to the big toes.
struct JointKeypointPair {
  int64_t smplx_joint;     // kinematic joint 0..21
  int64_t halpe_keypoint;  // Halpe-26 index
};
inline constexpr std::array<JointKeypointPair, 6> kTorsoPairs = {{
    {0, 19},   // pelvis - Hip
    {1, 11},   // left_hip - LHip
    {2, 12},   // right_hip - RHip
    {12, 18},  // neck - Neck
    {16, 5},   // left_shoulder - LShoulder
    {17, 6},   // right_shoulder - RShoulder
}};
inline constexpr std::array<JointKeypointPair, 11> kLimbPairs = {{
    {4, 13},   // left_knee - LKnee
    {5, 14},   // right_knee - RKnee
    {7, 15},   // left_ankle - LAnkle
    {8, 16},   // right_ankle - RAnkle
    {10, 20},  // left_foot - LBigToe
    {11, 21},  // right_foot - RBigToe
    {15, 0},   // head - Nose
    {18, 7},   // left_elbow - LElbow
    {19, 8},   // right_elbow - RElbow
    {20, 9},   // left_wrist - LWrist
    {21, 10},  // right_wrist - RWrist
}};

}  // namespace genzi::body
