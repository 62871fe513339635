#include "genzi/body/keypoint_tables.h"

#include <string>

#include "genzi/core/error.h"

namespace genzi::body {
namespace {

// SMPL-X output joints by name (kJointNames), for the tables below.
enum Joint : int64_t {
  pelvis = 0, left_hip = 1, right_hip = 2, left_knee = 4, right_knee = 5, left_ankle = 7, right_ankle = 8,
  neck = 12, left_shoulder = 16, right_shoulder = 17, left_elbow = 18, right_elbow = 19, left_wrist = 20,
  right_wrist = 21,
  nose = 55, right_eye = 56, left_eye = 57, right_ear = 58, left_ear = 59,
  left_big_toe = 60, left_small_toe = 61, left_heel = 62, right_big_toe = 63, right_small_toe = 64, right_heel = 65,
  first_landmark = 76,
};

constexpr std::array<Keypoint, 17> coco17 = {{
    {"nose", nose}, {"left_eye", left_eye}, {"right_eye", right_eye}, {"left_ear", left_ear},
    {"right_ear", right_ear}, {"left_shoulder", left_shoulder}, {"right_shoulder", right_shoulder},
    {"left_elbow", left_elbow}, {"right_elbow", right_elbow}, {"left_wrist", left_wrist},
    {"right_wrist", right_wrist}, {"left_hip", left_hip}, {"right_hip", right_hip}, {"left_knee", left_knee},
    {"right_knee", right_knee}, {"left_ankle", left_ankle}, {"right_ankle", right_ankle},
}};

constexpr std::array<Keypoint, 26> halpe26 = {{
    {"Nose", nose}, {"LEye", left_eye}, {"REye", right_eye}, {"LEar", left_ear}, {"REar", right_ear},
    {"LShoulder", left_shoulder}, {"RShoulder", right_shoulder}, {"LElbow", left_elbow}, {"RElbow", right_elbow},
    {"LWrist", left_wrist}, {"RWrist", right_wrist}, {"LHip", left_hip}, {"RHip", right_hip},
    {"LKnee", left_knee}, {"RKnee", right_knee}, {"LAnkle", left_ankle}, {"RAnkle", right_ankle},
    {"Head", kNoJoint}, {"Neck", neck}, {"Hip", pelvis},
    {"LBigToe", left_big_toe}, {"RBigToe", right_big_toe}, {"LSmallToe", left_small_toe},
    {"RSmallToe", right_small_toe}, {"LHeel", left_heel}, {"RHeel", right_heel},
}};

constexpr std::array<Keypoint, 6> wholebody_feet = {{
    {"left_big_toe", left_big_toe}, {"left_small_toe", left_small_toe}, {"left_heel", left_heel},
    {"right_big_toe", right_big_toe}, {"right_small_toe", right_small_toe}, {"right_heel", right_heel},
}};

constexpr std::array<std::string_view, 68> face_names = {
    "face_0", "face_1", "face_2", "face_3", "face_4", "face_5", "face_6", "face_7", "face_8", "face_9",
    "face_10", "face_11", "face_12", "face_13", "face_14", "face_15", "face_16", "face_17", "face_18",
    "face_19", "face_20", "face_21", "face_22", "face_23", "face_24", "face_25", "face_26", "face_27",
    "face_28", "face_29", "face_30", "face_31", "face_32", "face_33", "face_34", "face_35", "face_36",
    "face_37", "face_38", "face_39", "face_40", "face_41", "face_42", "face_43", "face_44", "face_45",
    "face_46", "face_47", "face_48", "face_49", "face_50", "face_51", "face_52", "face_53", "face_54",
    "face_55", "face_56", "face_57", "face_58", "face_59", "face_60", "face_61", "face_62", "face_63",
    "face_64", "face_65", "face_66", "face_67"
};

// Hand points: wrist, then thumb, index, middle, ring, pinky from base to tip. SMPL-X's MANO joints are stored
// index, middle, pinky, ring, thumb (3 each) from joint 25 (left) / 40 (right); fingertips are extra joints
// thumb, index, middle, ring, pinky from 66 (left) / 71 (right).
constexpr std::array<Keypoint, 21> hand(bool left) {
  const int64_t wrist = left ? left_wrist : right_wrist;
  const int64_t mano = left ? 25 : 40;
  const int64_t tips = left ? 66 : 71;
  constexpr std::array<int64_t, 5> mano_finger = {4, 0, 1, 3, 2};  // thumb, index, middle, ring, pinky
  constexpr std::array<std::array<std::string_view, 21>, 2> names = {{
      {"left_hand_root", "left_thumb1", "left_thumb2", "left_thumb3", "left_thumb4", "left_index1", "left_index2",
       "left_index3", "left_index4", "left_middle1", "left_middle2", "left_middle3", "left_middle4", "left_ring1",
       "left_ring2", "left_ring3", "left_ring4", "left_pinky1", "left_pinky2", "left_pinky3", "left_pinky4"},
      {"right_hand_root", "right_thumb1", "right_thumb2", "right_thumb3", "right_thumb4", "right_index1",
       "right_index2", "right_index3", "right_index4", "right_middle1", "right_middle2", "right_middle3",
       "right_middle4", "right_ring1", "right_ring2", "right_ring3", "right_ring4", "right_pinky1", "right_pinky2",
       "right_pinky3", "right_pinky4"},
  }};
  const auto& side = names[left ? 0 : 1];
  std::array<Keypoint, 21> out{};
  out[0] = {side[0], wrist};
  for (int64_t f = 0; f < 5; ++f) {
    for (int64_t k = 0; k < 3; ++k) out[1 + 4 * f + k] = {side[1 + 4 * f + k], mano + 3 * mano_finger[f] + k};
    out[1 + 4 * f + 3] = {side[1 + 4 * f + 3], tips + f};
  }
  return out;
}

template <std::size_t N, std::size_t... M>
constexpr std::array<Keypoint, (N + ... + M)> concat(const std::array<Keypoint, N>& first,
                                                    const std::array<Keypoint, M>&... rest) {
  std::array<Keypoint, (N + ... + M)> out{};
  std::size_t at = 0;
  for (const Keypoint& k : first) out[at++] = k;
  ((void)[&] { for (const Keypoint& k : rest) out[at++] = k; }(), ...);
  return out;
}

constexpr std::array<Keypoint, 68> face() {
  std::array<Keypoint, 68> out{};
  for (int64_t i = 0; i < 68; ++i) out[i] = {face_names[i], i < 17 ? kNoJoint : first_landmark + (i - 17)};
  return out;
}

}  // namespace

const std::array<Keypoint, 17> kCoco17Keypoints = coco17;
const std::array<Keypoint, 26> kHalpe26Keypoints = halpe26;
const std::array<Keypoint, 68> kHalpe68Keypoints = concat(halpe26, hand(true), hand(false));
const std::array<Keypoint, 133> kCocoWholeBody133Keypoints =
    concat(coco17, wholebody_feet, face(), hand(true), hand(false));

std::span<const KeypointLayout> keypoint_layouts() {
  static const std::array<KeypointLayout, 4> layouts = {{
      {"coco17", kCoco17Keypoints},
      {"halpe26", kHalpe26Keypoints},
      {"halpe68", kHalpe68Keypoints},
      {"coco_wholebody133", kCocoWholeBody133Keypoints},
  }};
  return layouts;
}

const KeypointLayout& keypoint_layout(std::string_view name) {
  for (const KeypointLayout& layout : keypoint_layouts()) {
    if (layout.name == name) return layout;
  }
  throw Error("unknown keypoint layout", {.field = "keypoint_layout", .value = std::string(name),
                                          .expected = "coco17, halpe26, halpe68 or coco_wholebody133"});
}

}  // namespace genzi::body
