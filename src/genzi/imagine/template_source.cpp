#include "genzi/imagine/template_source.h"

#include <torch/types.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <random>

#include "genzi/imagine/ascent_direction.h"
#include "genzi/body/keypoint_tables.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/lift/placement.h"
#include "genzi/render/appearance.h"
#include "genzi/render/renderer.h"
#include "genzi/render/silhouette.h"
#include "genzi/scene/mesh.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf.h"

namespace genzi::imagine {

namespace {

constexpr const char* kTemplateNote =
    "template mode: no image model was involved; the hypotheses are a posed template projected into the views";
// The top of the head continues the neck-to-nose line by this much past the neck (about where the crown of an
// upright head is; the Head point is not fitted, so it only has to look right).
constexpr double kHeadTopFromNeck = 1.7;

int halpe_index(std::string_view name) {
  for (std::size_t i = 0; i < body::kHalpe26Keypoints.size(); ++i)
    if (body::kHalpe26Keypoints[i].name == name) return int(i);
  throw Error("Halpe-26 has no such keypoint", {.field = "keypoint", .value = std::string(name)});
}

void require_fraction(double value, const char* key) {
  require(std::isfinite(value) && value >= 0 && value <= 1, "a template corruption fraction must be in [0, 1]",
          {.field = key, .value = std::to_string(value), .expected = "0..1"});
}

// Hypothesis k of a stage gets its own stream, a function of (seed, stage, k) only.
std::uint64_t hypothesis_seed(std::uint64_t seed, int stage, int k) {
  std::seed_seq sequence{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(stage), std::uint32_t(k)};
  std::mt19937_64 rng(sequence);
  return rng();
}

void check_request(const ImagineRequest& request) {
  require(request.scene && request.index && request.sdf && request.views,
          "an imagine request needs the scene, its ray index, the SDF and the views", {.field = "request"});
  require(!request.views->views.empty(), "an imagine request needs at least one view", {.field = "request.views"});
  require(request.count >= 1, "an imagine request must ask for at least one hypothesis",
          {.field = "request.count", .value = std::to_string(request.count), .expected = ">= 1"});
  require(request.stage == 0 || request.stage == 1, "imagination has stages 0 and 1",
          {.field = "request.stage", .value = std::to_string(request.stage), .expected = "0 or 1"});
  if (request.stage == 0) return;
  require(request.prior_masks && request.prior_vertices && !request.prior_vertices->empty(),
          "stage 1 needs the prior's masks and vertices", {.field = "request.prior_masks"});
  require(request.prior_masks->size() == request.views->views.size(), "stage 1 needs one prior mask per view",
          {.field = "request.prior_masks", .value = std::to_string(request.prior_masks->size()),
           .expected = std::to_string(request.views->views.size())});
  for (std::size_t v = 0; v < request.prior_masks->size(); ++v) {
    const Image8& mask = (*request.prior_masks)[v];
    const geometry::Camera& camera = request.views->views[v].camera;
    require(mask.channels == 1 && mask.width == camera.width && mask.height == camera.height,
            "a prior mask must be one channel of its view's size",
            {.field = fmt::format("request.prior_masks[{}]", v),
             .value = fmt::format("{}x{}x{}", mask.width, mask.height, mask.channels),
             .expected = fmt::format("{}x{}x1", camera.width, camera.height)});
  }
}

double mean_vertex_distance(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  require(a.size() == b.size(), "the prior has another vertex count than the template body",
          {.field = "request.prior_vertices", .value = std::to_string(b.size()), .expected = std::to_string(a.size())});
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += double((a[i] - b[i]).norm());
  return sum / double(a.size());
}

// What every view of one placement looks like: the scene with the body composited in, and the body's visible
// silhouette (left empty when `masks` is false).
struct PlacementRenders {
  std::vector<Image8> images;
  std::vector<Image8> masks;
};

PlacementRenders render_placement(const lift::PosedBody& body, const body::BodyModel& model,
                                  const render::Renderer& scene, const scene::RayIndex& occluders,
                                  const std::vector<views::View>& views, const render::RenderSettings& settings,
                                  bool masks) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "vertices are packed xyz floats");
  const at::Tensor vertices = torch::from_blob(const_cast<float*>(body.vertices.front().data()),
                                               {std::int64_t(body.vertices.size()), 3}, torch::kFloat32);
  const scene::TriangleMesh mesh = lift::body_triangle_mesh(vertices, model);
  const scene::RayIndex index(mesh);
  PlacementRenders out;
  for (const views::View& view : views) {
    out.images.push_back(render::render_with_body(scene, index, view.camera, settings).rgb);
    if (masks) out.masks.push_back(render::render_silhouette(view.camera, index, &occluders, settings.samples_per_pixel));
  }
  return out;
}

// An inpainting confined to the mask cannot show a person outside it: those keypoints are not detected. Points
// beyond the image's edge are left as stage 0 leaves them (template mode models a detector that extrapolates a
// person cut by the frame), so a prior cut by the frame keeps its views.
void drop_outside(lift::ViewKeypoints& keypoints, const Image8& mask) {
  for (lift::Keypoint2d& k : keypoints.keypoints) {
    const double x = std::floor(k.x), y = std::floor(k.y);
    const bool in_image = x >= 0 && y >= 0 && x < mask.width && y < mask.height;
    if (in_image && mask.at(int(x), int(y)) == 0) k.score = 0;
  }
}

std::string outlier_text(const lift::SyntheticObservations& observations, const std::vector<views::View>& views) {
  if (observations.outlier_views.empty()) return "no inconsistent views";
  std::string text;
  for (int v : observations.outlier_views)
    text += fmt::format("{}{} ({})", text.empty() ? "" : ", ", views[std::size_t(v)].id,
                        lift::outlier_kind_name(observations.outlier_kind[std::size_t(v)]));
  return "inconsistent views " + text;
}

}  // namespace

TemplateOptions TemplateOptions::from_config(const Config& config) {
  TemplateOptions options;
  options.corruption.noise_sigma = config.number("imagine.template.noise_sigma");
  require(std::isfinite(options.corruption.noise_sigma) && options.corruption.noise_sigma >= 0,
          "the template keypoint jitter must be >= 0",
          {.field = "imagine.template.noise_sigma", .value = std::to_string(options.corruption.noise_sigma),
           .expected = ">= 0 (of the image size)"});
  options.corruption.dropout_fraction = config.number("imagine.template.dropout_fraction");
  require_fraction(options.corruption.dropout_fraction, "imagine.template.dropout_fraction");
  options.corruption.outlier_view_fraction = config.number("imagine.template.outlier_view_fraction");
  require_fraction(options.corruption.outlier_view_fraction, "imagine.template.outlier_view_fraction");
  options.template_name = config.text("imagine.template.name");
  if (!options.template_name.empty()) {
    try {
      interaction_template(options.template_name);
    } catch (const Error& e) {
      throw Error(e.message(), {.field = "imagine.template.name", .value = options.template_name,
                                .expected = e.context().expected});
    }
  }
  options.render = render::RenderSettings::from_config(config);
  return options;
}

TemplateSource::TemplateSource(const body::BodyModel& model, const std::string& prompt, TemplateOptions options)
    : model_(model), options_(std::move(options)) {
  if (options_.template_name.empty()) {
    choice_ = choose_template(prompt);
    if (choice_.fallback)
      log::warn(fmt::format("template mode: no template matches the prompt '{}'; {}", prompt, choice_.reason));
  } else {
    choice_.chosen = &interaction_template(options_.template_name);
    choice_.reason = "imagine.template.name forces " + options_.template_name;
  }
  log::info(fmt::format("template mode: {} ({})", choice_.chosen->name, choice_.reason));
}

nlohmann::json TemplateSource::describe() const {
  const InteractionTemplate& t = *choice_.chosen;
  nlohmann::json alternatives = nlohmann::json::array();
  for (std::string_view name : choice_.alternatives) alternatives.push_back(std::string(name));
  return {{"mode", mode()},
          {"template", std::string(t.name)},
          {"description", std::string(t.description)},
          {"pose", std::string(t.pose)},
          {"support", std::string(support_surface_name(t.support))},
          {"reason", choice_.reason},
          {"fallback", choice_.fallback},
          {"alternatives", alternatives},
          {"note", kTemplateNote}};
}

std::vector<Hypothesis> TemplateSource::imagine(const ImagineRequest& request) {
  check_request(request);
  const InteractionTemplate& t = *choice_.chosen;
  const std::string pose(t.pose), decoy_pose(t.decoy_pose);
  const std::vector<views::View>& views = request.views->views;
  // On stairs a person faces up the flight, whatever the cameras' side.
  Eigen::Vector3d hint = options_.direction_hint;
  if (t.support == SupportSurface::step) {
    if (const auto up = ascent_direction(*request.index, request.views->point_world)) hint = *up;
  }
  const std::vector<lift::Placement> placements =
      lift::choose_placements(model_, pose, *request.sdf, request.views->point_world, hint, 0.0,
                              "template " + std::string(t.name));

  // Stage 0: hypothesis k takes the k-th best placement; stage 1: every hypothesis takes the one nearest the prior.
  std::vector<std::size_t> chosen(std::size_t(request.count));
  std::string prior_text;
  if (request.stage == 0) {
    // People in inpaintings mostly face the camera: the placements within 90 degrees of the hint (the cameras) take
    // turns, the ones facing away only when no other fits.
    std::vector<std::size_t> facing;
    for (std::size_t i = 0; i < placements.size(); ++i)
      if (std::abs(placements[i].yaw_from_hint_deg) <= 90.0) facing.push_back(i);
    if (facing.empty())
      for (std::size_t i = 0; i < placements.size(); ++i) facing.push_back(i);
    for (std::size_t k = 0; k < chosen.size(); ++k) chosen[k] = facing[k % facing.size()];
  } else {
    std::size_t nearest = 0;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < placements.size(); ++i) {
      const double d = mean_vertex_distance(placements[i].body.vertices, *request.prior_vertices);
      if (d < nearest_distance) {
        nearest = i;
        nearest_distance = d;
      }
    }
    std::fill(chosen.begin(), chosen.end(), nearest);
    prior_text = fmt::format(", the one nearest the prior of hypothesis {} (mean vertex distance {:.3f} m)",
                             request.prior_index, nearest_distance);
  }

  std::vector<geometry::Camera> cameras;
  for (const views::View& view : views) cameras.push_back(view.camera);
  const render::Renderer scene(*request.index, {render::Appearance::of_scene(*request.scene)});
  std::map<std::size_t, PlacementRenders> renders;  // by placement: hypotheses sharing one render it once
  const bool head_direction = lift::synthetic_pose(pose).anchor == lift::PoseAnchor::back ||
                              lift::synthetic_pose(pose).anchor == lift::PoseAnchor::side;

  std::vector<Hypothesis> hypotheses;
  for (int k = 0; k < request.count; ++k) {
    const std::size_t index = chosen[std::size_t(k)];
    const lift::Placement& placement = placements[index];
    if (!renders.contains(index))
      renders.emplace(index, render_placement(placement.body, model_, scene, *request.index, views, options_.render,
                                              request.stage == 0));
    const PlacementRenders& rendered = renders.at(index);
    const lift::PosedBody decoy =
        lift::pose_body(model_, decoy_pose, placement.body.orientation, placement.body.transl);
    lift::CorruptionOptions corruption = options_.corruption;
    corruption.seed = hypothesis_seed(request.seed, request.stage, k);
    const lift::SyntheticObservations observations =
        lift::synthesize_observations(cameras, placement.body.fit_joints, decoy.fit_joints, corruption);

    Hypothesis h;
    h.index = k;
    for (std::size_t v = 0; v < views.size(); ++v) {
      ViewHypothesis view;
      view.view = views[v].id;
      view.image = rendered.images[v];
      view.mask = request.stage == 0 ? rendered.masks[v] : (*request.prior_masks)[v];
      lift::ViewKeypoints keypoints = halpe26_from_targets(observations.targets[v], double(views[v].camera.width));
      keypoints.view = views[v].id;
      if (request.stage == 1) drop_outside(keypoints, view.mask);
      view.keypoints = std::move(keypoints);
      h.views.push_back(std::move(view));
    }
    h.note = fmt::format("template {} (pose {}), placement {} of {}{}: {} ({:.2f}, {:.2f}), turned {:g} degrees from "
                         "the hint, support {:.3f}; {}; {} keypoints dropped",
                         t.name, pose, index + 1, placements.size(), prior_text,
                         head_direction ? "head towards" : "facing", placement.direction.x(), placement.direction.y(),
                         placement.yaw_from_hint_deg, placement.support, outlier_text(observations, views),
                         observations.dropped_keypoints);
    hypotheses.push_back(std::move(h));
  }
  return hypotheses;
}

lift::ViewKeypoints halpe26_from_targets(const lift::ViewTargets& targets, double image_size) {
  require(std::isfinite(image_size) && image_size > 0, "the image size must be positive",
          {.field = "image_size", .value = std::to_string(image_size), .expected = "> 0"});
  lift::ViewKeypoints out;
  out.view = targets.view;
  out.keypoints.assign(body::kHalpe26Keypoints.size(), {});
  auto detected = [&](const body::JointKeypointPair& pair, std::size_t target) {
    out.keypoints[std::size_t(pair.halpe_keypoint)] = {targets.xy[target].x() * image_size,
                                                       targets.xy[target].y() * image_size, targets.score[target]};
  };
  for (std::size_t i = 0; i < body::kTorsoPairs.size(); ++i) detected(body::kTorsoPairs[i], i);
  for (std::size_t i = 0; i < body::kLimbPairs.size(); ++i) detected(body::kLimbPairs[i], lift::kNumTorsoTargets + i);
  // The points without a target sit on their nearest target, undetected.
  auto undetected_at = [&](std::string_view name, std::string_view nearest) {
    const lift::Keypoint2d from = out.keypoints[std::size_t(halpe_index(nearest))];
    out.keypoints[std::size_t(halpe_index(name))] = {from.x, from.y, 0.0};
  };
  for (std::string_view face : {"LEye", "REye", "LEar", "REar"}) undetected_at(face, "Nose");
  undetected_at("LSmallToe", "LBigToe");
  undetected_at("RSmallToe", "RBigToe");
  undetected_at("LHeel", "LAnkle");
  undetected_at("RHeel", "RAnkle");
  const lift::Keypoint2d neck = out.keypoints[std::size_t(halpe_index("Neck"))];
  const lift::Keypoint2d nose = out.keypoints[std::size_t(halpe_index("Nose"))];
  out.keypoints[std::size_t(halpe_index("Head"))] = {neck.x + kHeadTopFromNeck * (nose.x - neck.x),
                                                     neck.y + kHeadTopFromNeck * (nose.y - neck.y),
                                                     std::min(neck.score, nose.score)};
  return out;
}

}  // namespace genzi::imagine
