// genzi fit --scene F --views views.json --keypoints kp.json --out DIR [--hypothesis ID] [--sdf DIR|F.json | --no-sdf]
// [--body F.npz] [--vposer F] [--stage 0|1] [--init params_state.json] [--fixed-view-weights] [--unit U --up A]
// [--config F] [--set k=v]...: fit SMPL-X to the 2D keypoint hypotheses of the views (reference spec 6).
//
// Each hypothesis is fitted on its accepted views (keypoints.score_thresh / keypoints.min_joints) into DIR/hyp_NNN,
// or into DIR itself when only one is fitted; see genzi/lift/fit_outputs.h for the files, plus
// overlay_view{NNN}.png per view. DIR gets config.yaml and fit_summary.json (every hypothesis: fitted, skipped
// for want of accepted views, or failed). A fit whose energy turned non-finite still writes its last good state,
// then the command fails with the fit's message.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <torch/types.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/body/vposer.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/lift/fit.h"
#include "genzi/lift/fit_outputs.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/lift/keypoints.h"
#include "genzi/render/renderer.h"
#include "genzi/scene/import.h"
#include "genzi/scene/prox_sdf.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"
#include "genzi/scene/sdf_torch.h"
#include "genzi/views/views_json.h"

namespace {

namespace fs = std::filesystem;
using namespace genzi;
using nlohmann::json;

struct FitArgs {
  std::string scene_file;
  std::string views_file;
  std::string keypoints_file;
  std::string out_dir;
  std::optional<int> hypothesis;
  std::string sdf;
  bool no_sdf = false;
  std::string body_file;
  std::string vposer_file;
  int stage = 0;
  std::string init_file;
  bool fixed_view_weights = false;
  std::string unit;
  std::string up;
  cli::ConfigFlags config;
};

// Everything the hypotheses share.
struct FitContext {
  Config config;
  std::unique_ptr<scene::Scene> scene;  // on the heap: the index keeps a reference to its mesh
  std::unique_ptr<scene::RayIndex> scene_index;
  views::ViewSet views;
  body::BodyModel model;
  std::string body_description;
  std::optional<body::Vposer> vposer;
  std::optional<scene::SdfTensor> sdf;
  std::optional<lift::FitState> init;
};

body::BodyModel load_body(const FitArgs& args, const Config& config, std::string& description) {
  const body::BodyModelOptions options{.num_pca_comps = config.integer("lift.num_pca_comps")};
  if (!args.body_file.empty()) {
    description = args.body_file;
    return body::BodyModel::load(args.body_file, options);
  }
  description = "genzi stand-in (generated in memory; not SMPL-X)";
  log::info("no --body given: using the generated stand-in body model (see genzi body standin)");
  return body::BodyModel(body::model_data_from_npz(body::make_standin_model(), "genzi stand-in (generated)"), options);
}

std::optional<scene::SdfTensor> load_sdf(const FitArgs& args, const Config& config, const scene::RayIndex& index,
                                         const Eigen::Vector3d& point_world) {
  if (args.no_sdf) {
    log::info("--no-sdf: the scene terms are skipped");
    return std::nullopt;
  }
  if (!args.sdf.empty()) {
    const fs::path given = args.sdf;
    const fs::path json_path = fs::is_directory(given) ? given / "sdf.json" : given;
    return scene::SdfTensor(scene::read_prox_sdf(json_path), c10::kCPU);
  }
  const std::vector<double> box = config.numbers("sdf.box_size");
  require(box.size() == 3, "the SDF box needs three sizes",
          {.field = "sdf.box_size", .value = std::to_string(box.size()) + " values", .expected = "[x, y, z] (metres)"});
  log::info("no --sdf given: building the scene SDF around the interaction point");
  const scene::SdfGrid grid = scene::build_sdf(index, point_world, Eigen::Vector3d(box[0], box[1], box[2]),
                                               config.number("sdf.voxel_size"), scene::parse_sign_method(config.text("sdf.sign")),
                                               static_cast<float>(config.number("sdf.sign_reach")));
  return scene::SdfTensor(grid, c10::kCPU);
}

FitContext load_context(const FitArgs& args) {
  require(args.stage == 0 || args.stage == 1, "unknown stage", {.field = "--stage", .value = std::to_string(args.stage), .expected = "0 or 1"});
  require(!(args.no_sdf && !args.sdf.empty()), "--sdf and --no-sdf exclude each other", {.field = "--no-sdf"});
  Config config = cli::resolve_config(args.config);
  if (!args.unit.empty()) config.set("scene.unit", args.unit, "--unit");
  if (!args.up.empty()) config.set("scene.up", args.up, "--up");
  if (args.fixed_view_weights) config.set("lift.learn_view_weights", "false", "--fixed-view-weights");
  const scene::ImportOptions import{.unit = config.text("scene.unit"), .up = config.text("scene.up")};
  scene::validate(import);

  views::ViewSet views = views::read_views_json(args.views_file);
  require(!views.views.empty(), "no views", {.file = args.views_file, .field = "views", .expected = "at least one view"});
  auto scene = std::make_unique<scene::Scene>(scene::load_scene(args.scene_file, import));
  require(scene->normalization.file_to_world.isApprox(views.file_to_world, 1e-9),
          "the scene is imported differently from when the views were chosen",
          {.file = args.views_file, .field = "file_to_world",
           .expected = "the same scene.unit and scene.up as `genzi views` used (see its config.yaml)"});
  auto index = std::make_unique<scene::RayIndex>(scene->mesh);

  std::string description;
  body::BodyModel model = load_body(args, config, description);
  std::optional<body::Vposer> vposer;
  if (!args.vposer_file.empty()) vposer = body::Vposer::load(args.vposer_file, {.dtype = model.data().dtype()});
  std::optional<lift::FitState> init;
  if (!args.init_file.empty()) {
    init = lift::read_fit_state_json(args.init_file);
    const body::PoseSpace space = vposer ? body::PoseSpace::vposer : body::PoseSpace::axis_angle;
    require(init->pose_space == space, "the initial state's pose space does not match this run",
            {.file = args.init_file, .field = "pose_space", .value = std::string(body::pose_space_name(init->pose_space)),
             .expected = std::string(body::pose_space_name(space)) + (vposer ? " (--vposer given)" : " (no --vposer)")});
    require(int64_t(init->betas.size()) == model.options().num_betas, "the initial state has the wrong number of betas",
            {.file = args.init_file, .field = "betas", .value = std::to_string(init->betas.size()),
             .expected = std::to_string(model.options().num_betas)});
  }
  std::optional<scene::SdfTensor> sdf = load_sdf(args, config, *index, views.point_world);
  return FitContext{std::move(config), std::move(scene), std::move(index), std::move(views), std::move(model),
                    std::move(description), std::move(vposer), std::move(sdf), std::move(init)};
}

// Files of an earlier run that this one might not replace.
void remove_stale_outputs(const fs::path& dir) {
  std::error_code ignored;
  fs::remove(dir / "fit.json", ignored);
  if (!fs::is_directory(dir, ignored)) return;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ignored)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("overlay_view", 0) == 0 && entry.path().extension() == ".png") fs::remove(entry.path(), ignored);
  }
}

std::string hypothesis_dir_name(int id) {
  char name[32];
  std::snprintf(name, sizeof name, "hyp_%03d", id);
  return name;
}

json id_list(const std::vector<int>& ids) { return json(ids); }

// Fits one hypothesis into `dir`; returns its summary entry.
json fit_hypothesis(const FitContext& c, const FitArgs& args, const body::KeypointLayout& layout,
                    const lift::KeypointHypothesis& hypothesis, const fs::path& dir) {
  const lift::AcceptedViews s = lift::accept_views(c.views, layout, hypothesis, lift::acceptance_rule(c.config), args.keypoints_file);
  json summary = {{"id", hypothesis.id}, {"dir", dir.string()}, {"dropped_views", id_list(s.dropped)}};
  if (!s.dropped.empty()) {
    std::string list;
    for (int id : s.dropped) list += (list.empty() ? "" : ", ") + std::to_string(id);
    log::info("hypothesis " + std::to_string(hypothesis.id) + ": views dropped (too few keypoints detected): " + list);
  }
  if (s.targets.empty()) {
    const std::string message = "no view has enough detected keypoints (keypoints.min_joints of 17 at score >= keypoints.score_thresh)";
    log::warn("hypothesis " + std::to_string(hypothesis.id) + " skipped: " + message);
    summary["status"] = "skipped";
    summary["message"] = message;
    summary["views"] = json::array();
    return summary;
  }
  std::vector<int> used;
  for (const lift::ViewTargets& t : s.targets) used.push_back(t.view);
  summary["views"] = id_list(used);
  log::info("hypothesis " + std::to_string(hypothesis.id) + ": fitting on " + std::to_string(used.size()) + " views");

  lift::FitInput input;
  input.model = &c.model;
  input.vposer = c.vposer ? &*c.vposer : nullptr;
  input.cameras = s.cameras;
  input.targets = s.targets;
  input.sdf = c.sdf ? &*c.sdf : nullptr;
  const body::Vposer* vposer = c.vposer ? &*c.vposer : nullptr;
  if (c.init) {
    input.init = *c.init;
  } else {
    const lift::FitStart start = lift::fit_start(c.model, c.config, c.views, s,
                                                 vposer ? body::PoseSpace::vposer : body::PoseSpace::axis_angle);
    log::info("hypothesis " + std::to_string(hypothesis.id) + ": " + start.method + " start (" + start.detail + ")");
    input.init = start.state;
    summary["start"] = {{"method", start.method}, {"detail", start.detail}};
  }
  if (c.init) input.joints3d_init = lift::state_body(c.model, vposer, *c.init).joints[0];
  input.interaction_point = c.views.point_world;
  const lift::BodyFit fit = lift::fit_body(input, lift::FitOptions::from_config(c.config, args.stage));

  remove_stale_outputs(dir);
  const lift::FitRunInfo info{.hypothesis = hypothesis.id, .stage = args.stage, .body_model = c.body_description,
                              .fixed_view_weights = !c.config.flag("lift.learn_view_weights")};
  const render::Renderer renderer(*c.scene_index, {render::Appearance::of_scene(*c.scene)});
  lift::write_fit_overlays(dir, renderer, render::RenderSettings::from_config(c.config), s, fit, c.model);
  lift::write_fit_outputs(dir, c.model, fit, info);
  summary["status"] = fit.failure ? "failed" : "fitted";
  summary["message"] = fit.failure ? json(*fit.failure) : json(nullptr);
  summary["steps_done"] = fit.steps_done;
  return summary;
}

void run_fit(const FitArgs& args) {
  // The keypoints come first: they are the input most often malformed, and cheap to check.
  const lift::KeypointFile keypoints = lift::read_keypoints_json(args.keypoints_file);
  const body::KeypointLayout& layout = body::keypoint_layout(keypoints.layout);
  std::vector<const lift::KeypointHypothesis*> chosen;
  for (const lift::KeypointHypothesis& h : keypoints.hypotheses) {
    if (!args.hypothesis || h.id == *args.hypothesis) chosen.push_back(&h);
  }
  require(!chosen.empty(), args.hypothesis ? "no hypothesis with this id" : "the file has no hypotheses",
          {.file = args.keypoints_file, .field = args.hypothesis ? "--hypothesis" : "hypotheses",
           .value = args.hypothesis ? std::to_string(*args.hypothesis) : "", .expected = "at least one hypothesis"});

  const FitContext context = load_context(args);
  const fs::path out = args.out_dir;
  fs::create_directories(out);
  context.config.write(out / "config.yaml");

  json summary = json::array();
  std::optional<std::string> failure;
  for (const lift::KeypointHypothesis* h : chosen) {
    const fs::path dir = chosen.size() == 1 ? out : out / hypothesis_dir_name(h->id);
    summary.push_back(fit_hypothesis(context, args, layout, *h, dir));
    const json& entry = summary.back();
    std::printf("hypothesis %d: %s (%s)\n", h->id, entry["status"].get<std::string>().c_str(), dir.string().c_str());
    if (entry["status"] == "failed" && !failure) {
      failure = "hypothesis " + std::to_string(h->id) + ": " + entry["message"].get<std::string>();
    }
  }
  write_file_atomically(out / "fit_summary.json", json{{"keypoints", args.keypoints_file}, {"hypotheses", summary}}.dump(1) + "\n");
  if (failure) throw Error("the fit failed: " + *failure + " (the last good state was written)", {.file = args.keypoints_file});
  const bool any_fitted = std::any_of(summary.begin(), summary.end(), [](const json& e) { return e["status"] == "fitted"; });
  require(any_fitted, "no hypothesis had a view with enough detected keypoints; nothing was fitted",
          {.file = args.keypoints_file, .field = "hypotheses", .expected = "see fit_summary.json"});
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* fit = app.add_subcommand("fit", "fit SMPL-X to 2D keypoints in the chosen views (robust view-weighted lifting)");
  fit->add_option("--scene", args->scene_file, "the scene file the views were chosen in")->required();
  fit->add_option("--views", args->views_file, "views.json written by `genzi views`")->required();
  fit->add_option("--keypoints", args->keypoints_file, "keypoints.json: per hypothesis, the 2D keypoints of each view")->required();
  fit->add_option("--out", args->out_dir, "output folder")->required();
  fit->add_option("--hypothesis", args->hypothesis, "fit only this hypothesis id, into --out itself (default: all)");
  fit->add_option("--sdf", args->sdf, "scene SDF: a folder or sdf.json written by `genzi sdf` (default: build one around the point)");
  fit->add_flag("--no-sdf", args->no_sdf, "skip the scene penetration and contact terms");
  fit->add_option("--body", args->body_file, "SMPL-X model npz (default: the generated stand-in)");
  fit->add_option("--vposer", args->vposer_file, "VPoser V02_05 weights (.ckpt, .npz, .safetensors); without: axis-angle pose");
  fit->add_option("--stage", args->stage, "0: initial fit, 1: refinement (lift.weights.stage1)")->check(CLI::IsMember({0, 1}));
  fit->add_option("--init", args->init_file, "params_state.json of an earlier fit to start from (stage 1)");
  fit->add_flag("--fixed-view-weights", args->fixed_view_weights, "every view weight fixed at 1 (sets lift.learn_view_weights=false)");
  fit->add_option("--unit", args->unit, "the scene file's length unit (default: config scene.unit)")
      ->check(CLI::IsMember({"auto", "m", "cm", "mm", "in"}));
  fit->add_option("--up", args->up, "the scene file's up axis (default: config scene.up)")->check(CLI::IsMember({"auto", "y", "z"}));
  cli::add_config_flags(*fit, args->config);
  fit->callback([args] { run_fit(*args); });
}
