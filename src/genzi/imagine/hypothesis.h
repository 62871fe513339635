#pragma once
// What imagination produces for one prompt and stage: hypotheses, each a person seen in every view (the
// reference's inpainting index k across the K views, spec §1.2), and the interface of what produces them.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/lift/keypoints.h"
#include "genzi/views/view_set.h"

namespace genzi::scene {
struct Scene;
class RayIndex;
struct SdfGrid;
}  // namespace genzi::scene

namespace genzi::imagine {

struct ViewHypothesis {
  int view = 0;     // id in the ViewSet
  Image8 image;     // the imagined view, RGB, the view's size
  Image8 mask;      // where the person is, 1 channel 0/255 (the inpainting mask actually used)
  // The person's 2D pose in the source's keypoint layout, when the source also stands in for pose estimation
  // (template mode); none when a 2D pose estimator must look at `image`, or when it found nobody.
  std::optional<lift::ViewKeypoints> keypoints;
  // Diffusion: (step, mask) of the recorded denoising steps, the reference's view{v}/mask_{i}.png; else empty.
  std::vector<std::pair<int, Image8>> step_masks;
};

struct Hypothesis {
  int index = 0;                      // k
  std::vector<ViewHypothesis> views;  // one per view, ViewSet order
  std::string note;                   // what this hypothesis is, for run.json and the report
};

struct ImagineRequest {
  const scene::Scene* scene = nullptr;       // world frame
  const scene::RayIndex* index = nullptr;    // over scene->mesh
  const scene::SdfGrid* sdf = nullptr;       // around the point
  const views::ViewSet* views = nullptr;
  const std::vector<Image8>* view_images = nullptr;  // the scene renders, one per view
  std::string prompt;
  int stage = 0;
  int count = 1;                             // hypotheses to make (inpaints_per_view[stage])
  // Stage 1: the prior's silhouette in every view, dilated (the fixed inpainting masks), and its vertices.
  const std::vector<Image8>* prior_masks = nullptr;
  const std::vector<Eigen::Vector3f>* prior_vertices = nullptr;
  int prior_index = -1;                      // which stage-0 hypothesis the prior came from
  std::uint64_t seed = 1;
};

class HypothesisSource {
 public:
  virtual ~HypothesisSource() = default;
  virtual std::string mode() const = 0;            // "template" | "diffusion"
  virtual std::string keypoint_layout() const = 0; // the layout of ViewHypothesis::keypoints
  // What this source is and how it chose (template, reason; or the models), for run.json and the report.
  virtual nlohmann::json describe() const = 0;
  virtual std::vector<Hypothesis> imagine(const ImagineRequest& request) = 0;
};

}  // namespace genzi::imagine
