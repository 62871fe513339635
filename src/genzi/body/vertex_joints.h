#pragma once
// The SMPL-X output joint table: 55 kinematic joints, then the 21 joints smplx's VertexJointSelector takes
// from posed vertices, then the 51 static face landmarks, 127 in all, in smplx's order (JOINT_NAMES in
// smplx/joint_names.py). Other modules (keypoint maps, skeleton overlays) index joints through these.
#include <array>
#include <cstdint>
#include <string_view>

namespace genzi::body {

inline constexpr int64_t kSmplxVertexCount = 10475;  // SMPL-X's mesh (and the stand-in's, standin.h)
inline constexpr int64_t kNumJoints = 55;            // pelvis, 21 body, jaw, 2 eyes, 2 x 15 hand
inline constexpr int64_t kNumBodyJoints = 21;        // body_pose: joints 1..21
inline constexpr int64_t kNumHandJoints = 15;
inline constexpr int64_t kNumVertexJoints = 21;      // face 5, feet 6, fingertips 10
inline constexpr int64_t kNumLandmarks = 51;         // static face landmarks
inline constexpr int64_t kNumOutputJoints = kNumJoints + kNumVertexJoints + kNumLandmarks;  // 127

// Index of the first extra vertex joint and of the first landmark in the output joints.
inline constexpr int64_t kFirstVertexJoint = kNumJoints;
inline constexpr int64_t kFirstLandmark = kNumJoints + kNumVertexJoints;

extern const std::array<std::string_view, kNumOutputJoints> kJointNames;

// The official SMPL-X vertex of each extra joint (smplx vertex_ids.py), in output order: nose, right eye,
// left eye, right ear, left ear, left big toe, left small toe, left heel, right big toe, right small toe,
// right heel, left thumb / index / middle / ring / pinky tip, right thumb / index / middle / ring / pinky tip.
// A stand-in model carries its own ids in this order (npz key genzi_vertex_joint_ids).
extern const std::array<int64_t, kNumVertexJoints> kSmplxVertexJointIds;

}  // namespace genzi::body
