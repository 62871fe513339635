#include "genzi/pose2d/estimator.h"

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

}  // namespace genzi::pose2d
