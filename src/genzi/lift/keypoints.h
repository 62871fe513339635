#pragma once
// 2D keypoint hypotheses (what a pose detector, or template mode, says about each view) and the 17 fitting
// targets the lifting uses (the reference's 6 torso + 11 limb pairs, body/keypoint_tables.h).
//
// keypoints.json (`genzi fit --keypoints`):
// {
//   "layout": "halpe26" | "halpe68" | "coco17" | "coco_wholebody133",
//   "hypotheses": [
//     {"id": 0, "views": [{"view": 0, "keypoints": [[x, y, score], ...]}, ...]},   // one entry per person
//     ...                                                                          // hypothesis per view
//   ]
// }
// x, y are pixels of the view's image (origin top-left, y down, as geometry::Camera::project); the list has
// the layout's keypoint count. A view without a detection is left out of a hypothesis.
//
// Fitting keypoints per layout: Halpe-26/68 use the reference's pairs directly. COCO-17 and COCO-WholeBody have
// no Hip and Neck points; genzi takes the midpoint of the two hips and of the two shoulders, with the smaller of
// the two scores (Halpe's Hip and Neck are annotated near those midpoints). COCO-17 has no big toes: those two
// targets get score 0, so a COCO-17 view can pass the 13-of-17 acceptance with 15 possible points.
#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "genzi/body/keypoint_tables.h"

namespace genzi::lift {

inline constexpr int kNumTorsoTargets = 6;
inline constexpr int kNumLimbTargets = 11;
inline constexpr int kNumFitTargets = kNumTorsoTargets + kNumLimbTargets;  // torso first, then limbs
// The SMPL-X joint of each target (kTorsoPairs then kLimbPairs).
std::array<int64_t, kNumFitTargets> fit_target_joints();
// The SMPL-X joints among the targets that `layout` has no keypoint for (COCO-17: left_foot and right_foot,
// which the reference fits to the big toes); their targets always get score 0.
std::vector<std::string> fit_targets_without_keypoint(std::string_view layout);

struct Keypoint2d {
  double x = 0, y = 0;  // pixels
  double score = 0;
};

struct ViewKeypoints {
  int view = 0;                       // id in views.json
  std::vector<Keypoint2d> keypoints;  // the layout's count
};

struct KeypointHypothesis {
  int id = 0;
  std::vector<ViewKeypoints> views;
};

struct KeypointFile {
  std::string layout = "halpe26";
  std::vector<KeypointHypothesis> hypotheses;
};

KeypointFile read_keypoints_json(const std::filesystem::path& path);
void write_keypoints_json(const std::filesystem::path& path, const KeypointFile& file);  // atomic

// One view's fitting targets.
struct ViewTargets {
  int view = 0;
  std::array<Eigen::Vector2d, kNumFitTargets> xy{};  // pixels / image size
  std::array<double, kNumFitTargets> score{};        // raw scores (0 where the layout lacks the point)
};

// The 17 targets of one detection in `layout` (throws genzi::Error on an unknown layout or a wrong count).
ViewTargets fit_targets(const body::KeypointLayout& layout, const ViewKeypoints& keypoints, double image_size);

// The reference's view acceptance (spec §5.5): at least min_joints of the 17 scores >= score_thresh.
struct AcceptanceRule {
  double score_thresh = 0.25;
  int min_joints = 13;
};
bool accept_view(const ViewTargets& targets, const AcceptanceRule& rule);

}  // namespace genzi::lift
