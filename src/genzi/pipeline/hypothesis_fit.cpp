#include "genzi/pipeline/hypothesis_fit.h"

#include <torch/types.h>

#include <fmt/format.h>

#include <numeric>

#include "genzi/body/keypoint_tables.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/eval/physical.h"
#include "genzi/lift/fit_outputs.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/pipeline/ranking.h"
#include "genzi/pose2d/person_box.h"
#include "genzi/render/silhouette.h"

namespace genzi::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string keypoint_layout(const RunContext& c) { return c.pose ? c.pose->layout() : c.source->keypoint_layout(); }

// Real mode: the pose estimator reads each inpainted view on its mask's box (spec §5: top-down on the person the
// inpainting painted). A view whose mask is empty gets no keypoints and is dropped like an undetected one.
imagine::Hypothesis with_detections(const RunContext& c, const imagine::Hypothesis& hypothesis, json& no_person) {
  imagine::Hypothesis out = hypothesis;
  if (!c.pose) return out;
  for (imagine::ViewHypothesis& view : out.views) {
    if (view.keypoints) continue;
    const std::optional<std::array<double, 4>> box = pose2d::mask_bounding_box(view.mask);
    if (!box) {
      no_person.push_back(view.view);
      continue;
    }
    view.keypoints = pose2d::view_keypoints(c.pose->estimate(view.image, *box), view.view);
  }
  return out;
}

void write_hypothesis_inputs(const RunContext& c, const imagine::Hypothesis& hypothesis, const fs::path& dir) {
  lift::KeypointFile keypoints{.layout = keypoint_layout(c), .hypotheses = {{.id = hypothesis.index, .views = {}}}};
  for (const imagine::ViewHypothesis& view : hypothesis.views) {
    if (!view.image.empty()) write_image(dir / fmt::format("view_{:03d}.png", view.view), view.image);
    if (!view.mask.empty()) write_image(dir / fmt::format("mask_{:03d}.png", view.view), view.mask);
    for (const auto& [step, mask] : view.step_masks)
      write_image(dir / fmt::format("view_{:03d}", view.view) / fmt::format("mask_{:03d}.png", step), mask);
    if (view.keypoints) keypoints.hypotheses[0].views.push_back(*view.keypoints);
  }
  lift::write_keypoints_json(dir / "keypoints.json", keypoints);
}

// §8.1: the CLIP cosine of the fitted body composited into the scene, in every view of the stage.
std::vector<double> fit_clip_cosines(const RunContext& c, const lift::BodyFit& fit) {
  const scene::TriangleMesh mesh = lift::body_triangle_mesh(fit.vertices, *c.model);
  const scene::RayIndex body(mesh);  // keeps a reference to the mesh
  std::vector<Image8> renders;
  for (const views::View& view : c.views.views)
    renders.push_back(render::render_with_body(*c.renderer, body, view.camera, c.render).rgb);
  return c.clip->view_cosines(renders, c.clip_prompt);
}

lift::KeypointHypothesis keypoints_of(const imagine::Hypothesis& hypothesis) {
  lift::KeypointHypothesis out{.id = hypothesis.index, .views = {}};
  for (const imagine::ViewHypothesis& view : hypothesis.views) {
    if (view.keypoints) out.views.push_back(*view.keypoints);
  }
  return out;
}

json metrics_json(const RunContext& c, const lift::BodyFit& fit, const lift::AcceptedViews& accepted) {
  const eval::PhysicalMetrics physical =
      eval::physical_metrics(c.sdf_grid, lift::vertex_list(fit.vertices), c.config.number("generate.contact_thresh"));
  const std::vector<Eigen::Vector3d> joints = lift::joint_list(fit.joints, fit.joints.size(0));
  const double error = fit_error_2d(joints, accepted.cameras, accepted.targets, fit.view_weights,
                                    c.config.number("keypoints.score_thresh"));
  json metrics = {{"non_collision", physical.non_collision}, {"contact", physical.contact}, {"min_psi", physical.min_psi},
                  {"fit_error_2d", error}, {"rank_score", fit_rank_score(error, physical.non_collision, physical.contact)}};
  if (c.clip) {
    const std::vector<double> cosines = fit_clip_cosines(c, fit);
    // The reference's score: the mean over the views.
    metrics["clip_score"] = std::accumulate(cosines.begin(), cosines.end(), 0.0) / double(cosines.size());
    metrics["clip_view_cosines"] = cosines;
    metrics["clip_prompt"] = c.clip_prompt;
    metrics["rank_score"] = metrics["clip_score"];
  }
  return metrics;
}

}  // namespace

std::string hypothesis_dir_name(int stage, int index, const std::string& prior_dir) {
  const std::string own = fmt::format("stage{:03d}_hyp{:03d}", stage, index);
  return prior_dir.empty() ? own : prior_dir + "_" + own;
}

HypothesisOutcome fit_hypothesis(const RunContext& c, const imagine::Hypothesis& hypothesis, int stage,
                                 const std::optional<PriorFit>& prior, const fs::path& run_dir) {
  const std::string name = hypothesis_dir_name(stage, hypothesis.index, prior ? prior->dir : "");
  const fs::path dir = run_dir / name;
  fs::create_directories(dir);
  json no_person = json::array();
  const imagine::Hypothesis detected = with_detections(c, hypothesis, no_person);
  write_hypothesis_inputs(c, detected, dir);

  json summary = {{"dir", name}, {"stage", stage}, {"hypothesis", hypothesis.index},
                  {"prior", prior ? json(prior->dir) : json(nullptr)}, {"note", hypothesis.note}};
  if (c.pose) summary["no_person_views"] = no_person;
  const body::KeypointLayout& layout = body::keypoint_layout(keypoint_layout(c));
  const lift::AcceptedViews accepted = lift::accept_views(c.views, layout, keypoints_of(detected),
                                                          lift::acceptance_rule(c.config), (dir / "keypoints.json").string());
  summary["dropped_views"] = accepted.dropped;
  std::vector<int> used;
  for (const lift::ViewTargets& t : accepted.targets) used.push_back(t.view);
  summary["views"] = used;
  if (!accepted.dropped.empty()) {
    log::info(fmt::format("{}: {} views dropped (too few keypoints detected)", name, accepted.dropped.size()));
  }
  if (accepted.targets.empty()) {
    summary["status"] = "skipped";
    summary["message"] = "no view has enough detected keypoints (keypoints.min_joints of 17 at score >= keypoints.score_thresh)";
    log::warn(name + " skipped: " + summary["message"].get<std::string>());
    return {summary};
  }
  log::info(fmt::format("{}: fitting on {} views", name, used.size()));

  const body::Vposer* vposer = c.vposer_ptr();
  lift::FitInput input;
  input.model = c.model.get();
  input.vposer = vposer;
  input.cameras = accepted.cameras;
  input.targets = accepted.targets;
  input.sdf = c.sdf.get();
  input.interaction_point = c.views.point_world;
  if (prior) {
    input.init = prior->state;
    input.joints3d_init = lift::state_body(*c.model, vposer, prior->state).joints[0];
  } else {
    const lift::FitStart start = lift::fit_start(*c.model, c.config, c.views, accepted,
                                                 vposer ? body::PoseSpace::vposer : body::PoseSpace::axis_angle);
    log::info(fmt::format("{}: {} start ({})", name, start.method, start.detail));
    input.init = start.state;
    summary["start"] = {{"method", start.method}, {"detail", start.detail}};
  }
  const lift::BodyFit fit = lift::fit_body(input, lift::FitOptions::from_config(c.config, stage));

  const lift::FitRunInfo info{.hypothesis = hypothesis.index, .stage = stage, .body_model = c.body_description,
                              .fixed_view_weights = !c.config.flag("lift.learn_view_weights")};
  lift::write_fit_overlays(dir, *c.renderer, c.render, accepted, fit, *c.model);
  lift::write_fit_outputs(dir, *c.model, fit, info);
  summary["view_weights"] = fit.view_weights;
  summary["metrics"] = metrics_json(c, fit, accepted);
  summary["status"] = fit.failure ? "failed" : "fitted";
  summary["message"] = fit.failure ? *fit.failure : "";
  if (fit.failure) log::warn(name + " failed: " + *fit.failure);
  return {summary};
}

lift::FitState read_hypothesis_state(const fs::path& run_dir, const json& summary) {
  return lift::read_fit_state_json(run_dir / summary.at("dir").get<std::string>() / "params_state.json");
}

}  // namespace genzi::pipeline
