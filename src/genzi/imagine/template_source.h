#pragma once
// Template mode's HypothesisSource: no image model is involved. It chooses an interaction template from the
// prompt (interaction_templates.h), places it at the interaction point on the scene (lift/placement.h), and makes
// per-view 2D hypotheses the way diffusion plus a pose detector would:
//   * image: the scene view with the placed template body composited in, grey (render/silhouette.h); the scene
//     is rendered again, as compositing needs its depth (request.view_images are not used);
//   * mask: the template body's silhouette in that view where the scene does not hide it (stage 1: the prior's
//     dilated silhouette given);
//   * keypoints: Halpe-26, the template's joints projected into the view and corrupted per view
//     (lift/synthetic_observations.h: Gaussian jitter, keypoint dropout, a minority of inconsistent views showing
//     the decoy pose, the mirrored skeleton or a shifted one), so the robust lifting has real work to do.
// Halpe points without a fitting counterpart get the nearest sensible value (Head: the neck-to-nose line
// continued) or sit on their nearest target with score 0 (eyes, ears, small toes, heels).
//
// Stage 0, hypothesis k uses the k-th best placement among those turned at most 90 degrees from the direction hint
// (the cameras: people in inpaintings mostly face the camera; all placements when none is), cycling when there are
// fewer than count, so the hypotheses differ the way different inpaintings would. Stage 1 keeps the
// placement closest to the prior (smallest mean vertex distance) and draws fresh corruption; keypoints that fall
// outside the prior's mask lose their score, as an inpainting confined to the mask would lose them.
// Randomness: std::mt19937_64 seeded from request.seed, the stage and k; the same request gives the same
// hypotheses.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/core/config.h"
#include "genzi/imagine/hypothesis.h"
#include "genzi/imagine/interaction_templates.h"
#include "genzi/lift/synthetic_observations.h"
#include "genzi/render/settings.h"

namespace genzi::imagine {

struct TemplateOptions {
  lift::CorruptionOptions corruption;  // seed is replaced per hypothesis
  std::string template_name;           // forced template ("" = choose from the prompt)
  Eigen::Vector3d direction_hint = Eigen::Vector3d::UnitX();  // world; yaws are tried around it
  render::RenderSettings render;       // for the images

  // imagine.template.* of the config: noise_sigma, dropout_fraction, outlier_view_fraction, name.
  static TemplateOptions from_config(const Config& config);
};

class TemplateSource final : public HypothesisSource {
 public:
  // Chooses the template now (warning through log when the prompt matched nothing); `model` must outlive it.
  TemplateSource(const body::BodyModel& model, const std::string& prompt, TemplateOptions options);

  std::string mode() const override { return "template"; }
  std::string keypoint_layout() const override { return "halpe26"; }
  // {"mode": "template", "template": name, "description", "pose", "support", "reason", "fallback",
  //  "alternatives": [...], "note": "template mode: no image model was involved ..."}
  nlohmann::json describe() const override;
  std::vector<Hypothesis> imagine(const ImagineRequest& request) override;

  const TemplateChoice& choice() const { return choice_; }

 private:
  const body::BodyModel& model_;
  TemplateOptions options_;
  TemplateChoice choice_;
};

// Halpe-26 keypoints of one view from the 17 fitting targets (pixels): the targets' own Halpe points, and the
// Halpe points without a target (eyes, ears, small toes, heels, Head) from the nearest target or score 0.
lift::ViewKeypoints halpe26_from_targets(const lift::ViewTargets& targets, double image_size);

}  // namespace genzi::imagine
