#include "genzi/pose2d/estimator.h"

#include <algorithm>

#include "genzi/body/keypoint_tables.h"
#include "genzi/core/error.h"

namespace genzi::pose2d {

std::string layout_for_keypoint_count(int num_keypoints, const std::string& what) {
  std::string known;
  for (const body::KeypointLayout& layout : body::keypoint_layouts()) {
    if (int(layout.keypoints.size()) == num_keypoints) return std::string(layout.name);
    known += (known.empty() ? "" : ", ") + std::to_string(layout.keypoints.size()) + " (" + std::string(layout.name) + ")";
  }
  throw Error("no known keypoint layout has this many keypoints",
              {.file = what, .field = "keypoints", .value = std::to_string(num_keypoints), .expected = known});
}

lift::ViewKeypoints view_keypoints(const PoseDetection& detection, int view) {
  lift::ViewKeypoints out{.view = view, .keypoints = detection.keypoints};
  for (lift::Keypoint2d& k : out.keypoints) k.score = std::max(k.score, 0.0);
  return out;
}

}  // namespace genzi::pose2d
