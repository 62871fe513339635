// Keypoint layouts against the SMPL-X joint names (vertex_joints.h) and the reference's correspondence sets
// against spec §5.4, each checked through names so an index slip in either table shows.
#include "genzi/body/keypoint_tables.h"

#include <gtest/gtest.h>

#include <cctype>
#include <map>
#include <set>
#include <string>

#include "genzi/body/vertex_joints.h"
#include "genzi/core/error.h"

namespace genzi::body {
namespace {

// A keypoint name in SMPL-X's vocabulary: Halpe's "LBigToe" -> "left_big_toe", hand tips "left_index4" ->
// "left_index", hand roots -> the wrist, and the one renamed point, Halpe's "Hip" (the pelvis).
std::string smplx_name(std::string_view name) {
  if (name == "Hip") return "pelvis";
  if (name == "left_hand_root") return "left_wrist";
  if (name == "right_hand_root") return "right_wrist";
  std::string out(name);
  if (!out.empty() && std::isupper(static_cast<unsigned char>(out[0]))) {  // Halpe CamelCase
    std::string snake;
    std::size_t i = 0;
    if (out.size() > 1 && (out[0] == 'L' || out[0] == 'R') && std::isupper(static_cast<unsigned char>(out[1]))) {
      snake = out[0] == 'L' ? "left" : "right";
      i = 1;
    }
    for (; i < out.size(); ++i) {
      const char c = out[i];
      if (std::isupper(static_cast<unsigned char>(c))) {
        if (!snake.empty()) snake += '_';
        snake += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      } else {
        snake += c;
      }
    }
    return snake;
  }
  if (out.back() == '4' && (out.rfind("left_", 0) == 0 || out.rfind("right_", 0) == 0)) out.pop_back();  // tip
  return out;
}

std::string mirrored(std::string name) {
  auto swap = [&](const std::string& a, const std::string& b) {
    if (name.rfind(a, 0) == 0) {
      name = b + name.substr(a.size());
      return true;
    }
    return false;
  };
  if (swap("left", "right") || swap("right", "left")) return name;
  if (name.size() > 1 && std::isupper(static_cast<unsigned char>(name[1]))) {
    if (name[0] == 'L') name[0] = 'R';
    else if (name[0] == 'R') name[0] = 'L';
  }
  return name;
}

TEST(KeypointTables, EveryMappedKeypointNamesItsSmplxJoint) {
  ASSERT_EQ(keypoint_layouts().size(), 4u);
  std::map<std::string, std::set<std::string>> unmapped;
  for (const KeypointLayout& layout : keypoint_layouts()) {
    EXPECT_EQ(&keypoint_layout(layout.name), &layout);
    std::set<int64_t> joints;
    std::map<std::string, int64_t> by_name;
    for (const Keypoint& k : layout.keypoints) {
      EXPECT_TRUE(by_name.emplace(std::string(k.name), k.smplx_joint).second) << layout.name << " repeats " << k.name;
      if (k.smplx_joint == kNoJoint) {
        unmapped[std::string(layout.name)].insert(std::string(k.name));
        continue;
      }
      ASSERT_GE(k.smplx_joint, 0);
      ASSERT_LT(k.smplx_joint, kNumOutputJoints);
      // Only a hand's root shares its joint (the wrist) with the body's wrist keypoint.
      const bool hand_root = k.name.ends_with("_hand_root");
      EXPECT_TRUE(joints.insert(k.smplx_joint).second || hand_root) << layout.name << ": two keypoints map to joint "
                                                                    << k.smplx_joint;
      if (k.name.rfind("face_", 0) == 0) {
        const int64_t i = std::stoll(std::string(k.name.substr(5)));
        EXPECT_EQ(k.smplx_joint, kFirstLandmark + i - 17) << k.name;  // iBUG points 17..67 are the 51 landmarks
      } else {
        EXPECT_EQ(kJointNames[k.smplx_joint], smplx_name(k.name)) << layout.name << " " << k.name;
      }
    }
    // Left and right keypoints map to mirrored joints.
    for (const Keypoint& k : layout.keypoints) {
      const auto other = by_name.find(mirrored(std::string(k.name)));
      ASSERT_NE(other, by_name.end()) << k.name;
      if (k.smplx_joint == kNoJoint || k.name.rfind("face_", 0) == 0) continue;
      EXPECT_EQ(mirrored(std::string(kJointNames[k.smplx_joint])), kJointNames[other->second]) << k.name;
    }
  }
  EXPECT_EQ(unmapped.count("coco17"), 0u);
  EXPECT_EQ(unmapped["halpe26"], (std::set<std::string>{"Head"}));
  EXPECT_EQ(unmapped["halpe68"], (std::set<std::string>{"Head"}));
  std::set<std::string> contour;
  for (int i = 0; i < 17; ++i) contour.insert("face_" + std::to_string(i));
  EXPECT_EQ(unmapped["coco_wholebody133"], contour);
  EXPECT_THROW(keypoint_layout("openpose25"), Error);
}

TEST(KeypointTables, LayoutsAreBuiltFromTheSameParts) {
  for (std::size_t i = 0; i < 17; ++i) {
    EXPECT_EQ(kCocoWholeBody133Keypoints[i].name, kCoco17Keypoints[i].name);
    EXPECT_EQ(kCocoWholeBody133Keypoints[i].smplx_joint, kCoco17Keypoints[i].smplx_joint);
    EXPECT_EQ(kHalpe26Keypoints[i].smplx_joint, kCoco17Keypoints[i].smplx_joint);  // Halpe starts with COCO-17
  }
  for (std::size_t i = 0; i < 26; ++i) EXPECT_EQ(kHalpe68Keypoints[i].name, kHalpe26Keypoints[i].name);
  // Halpe's feet are WholeBody's feet in another order: LBigToe RBigToe LSmallToe RSmallToe LHeel RHeel
  // against left big, small, heel, then right.
  const std::array<std::size_t, 6> halpe_of_wholebody_foot = {20, 22, 24, 21, 23, 25};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(kCocoWholeBody133Keypoints[17 + i].smplx_joint, kHalpe26Keypoints[halpe_of_wholebody_foot[i]].smplx_joint);
  }
  for (std::size_t i = 0; i < 42; ++i) {  // both hands
    EXPECT_EQ(kHalpe68Keypoints[26 + i].name, kCocoWholeBody133Keypoints[91 + i].name);
    EXPECT_EQ(kHalpe68Keypoints[26 + i].smplx_joint, kCocoWholeBody133Keypoints[91 + i].smplx_joint);
  }
  EXPECT_EQ(kCocoWholeBody133Keypoints[91].name, "left_hand_root");
  EXPECT_EQ(kCocoWholeBody133Keypoints[112].name, "right_hand_root");
  EXPECT_EQ(kCocoWholeBody133Keypoints[132].name, "right_pinky4");
  // iBUG-68 landmarks at their SMPL-X names: brow end, nose tip, eye and mouth corners, lip centres.
  const std::map<int, std::string_view> face = {
      {17, "right_eye_brow1"}, {26, "left_eye_brow1"}, {30, "nose4"}, {36, "right_eye1"}, {45, "left_eye1"},
      {48, "right_mouth_1"}, {54, "left_mouth_1"}, {57, "mouth_bottom"}, {62, "lip_top"}, {66, "lip_bottom"},
      {67, "right_lip_3"}};
  for (const auto& [i, name] : face) EXPECT_EQ(kJointNames[kCocoWholeBody133Keypoints[23 + i].smplx_joint], name) << i;
}

TEST(KeypointTables, ReferenceCorrespondenceSetsMatchTheSpec) {
  using Pair = std::pair<std::string_view, std::string_view>;
  const std::vector<Pair> torso = {{"pelvis", "Hip"},   {"left_hip", "LHip"},           {"right_hip", "RHip"},
                                   {"neck", "Neck"},    {"left_shoulder", "LShoulder"}, {"right_shoulder", "RShoulder"}};
  const std::vector<Pair> limb = {{"left_knee", "LKnee"},   {"right_knee", "RKnee"},   {"left_ankle", "LAnkle"},
                                  {"right_ankle", "RAnkle"}, {"left_foot", "LBigToe"},  {"right_foot", "RBigToe"},
                                  {"head", "Nose"},          {"left_elbow", "LElbow"},  {"right_elbow", "RElbow"},
                                  {"left_wrist", "LWrist"},  {"right_wrist", "RWrist"}};
  auto check = [](const auto& pairs, const std::vector<Pair>& spec) {
    ASSERT_EQ(pairs.size(), spec.size());
    for (std::size_t i = 0; i < spec.size(); ++i) {
      EXPECT_EQ(kJointNames[pairs[i].smplx_joint], spec[i].first) << i;
      EXPECT_EQ(kHalpe26Keypoints[pairs[i].halpe_keypoint].name, spec[i].second) << i;
    }
  };
  check(kTorsoPairs, torso);
  check(kLimbPairs, limb);
  std::set<int64_t> joints;
  for (const auto& p : kTorsoPairs) joints.insert(p.smplx_joint);
  for (const auto& p : kLimbPairs) joints.insert(p.smplx_joint);
  EXPECT_EQ(joints, (std::set<int64_t>{0, 1, 2, 4, 5, 7, 8, 10, 11, 12, 15, 16, 17, 18, 19, 20, 21}));
}

}  // namespace
}  // namespace genzi::body
