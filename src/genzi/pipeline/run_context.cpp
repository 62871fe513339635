#include "genzi/pipeline/run_context.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/imagine/diffusion_source.h"
#include "genzi/imagine/template_source.h"
#include "genzi/lift/keypoints.h"
#include "genzi/nn/device_dtype.h"
#include "genzi/nn/model_check.h"
#include "genzi/pose2d/estimator_loader.h"
#include "genzi/pipeline/run_record.h"
#include "genzi/render/appearance.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/import.h"
#include "genzi/scene/sdf_build.h"
#include "genzi/views/options.h"
#include "genzi/views/select.h"

namespace genzi::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::unique_ptr<scene::Scene> load_run_scene(const GenerateRequest& request, const Config& config) {
  if (request.scene == kBuiltinRoom) return std::make_unique<scene::Scene>(scene::make_builtin_room());
  require(fs::exists(request.scene), "the scene file does not exist",
          {.file = request.scene, .field = "--scene", .expected = "a glTF/GLB, OBJ, PLY or FBX file, or builtin:room"});
  const scene::ImportOptions import{.unit = config.text("scene.unit"), .up = config.text("scene.up")};
  scene::validate(import);
  auto scene = std::make_unique<scene::Scene>(scene::load_scene(request.scene, import));
  const scene::Normalization& n = scene->normalization;
  log::info("scene " + request.scene + ": unit " + n.unit + " (" + n.unit_reason + "), up " + std::string(1, n.up) +
            " (" + n.up_reason + ")");
  return scene;
}

std::unique_ptr<body::BodyModel> load_run_body(const GenerateRequest& request, const Config& config, std::string& description) {
  const body::BodyModelOptions options{.num_pca_comps = config.integer("lift.num_pca_comps")};
  if (!request.body_file.empty()) {
    description = request.body_file;
    return std::make_unique<body::BodyModel>(body::BodyModel::load(request.body_file, options));
  }
  description = "genzi stand-in (generated in memory; not SMPL-X)";
  log::info("no --body given: using the generated stand-in body model (see genzi body standin)");
  return std::make_unique<body::BodyModel>(
      body::model_data_from_npz(body::make_standin_model(), "genzi stand-in (generated)"), options);
}

json model_record(const std::string& path, const ModelSelection& models) {
  return {{"folder", path}, {"kind", nn::check_model_folder(path).kind}, {"dtype", models.dtype}, {"device", models.device}};
}

// Real mode: --sd needs --pose (the inpaintings carry no keypoints of their own); --clip is optional. Checked
// before the scene is loaded, so a wrong flag costs nothing.
void check_model_selection(const ModelSelection& m) {
  if (!m.real()) {
    require(m.pose_dir.empty() && m.clip_dir.empty(), "--pose and --clip read the inpainted views of real mode, which needs --sd",
            {.field = "--sd", .expected = "a Stable Diffusion inpainting folder with --pose / --clip"});
    return;
  }
  require(!m.pose_dir.empty(), "real mode needs a 2D pose model to read the inpainted views",
          {.field = "--pose", .expected = "a ViTPose folder or a top-down ONNX file beside --sd"});
  nn::parse_dtype(m.dtype, nn::parse_device(m.device));
}

void load_real_models(RunContext& c, const GenerateRequest& request) {
  const ModelSelection& m = request.models;
  const at::Device device = nn::parse_device(m.device);
  const at::ScalarType dtype = nn::parse_dtype(m.dtype, device);
  log::info("loading the inpainting model " + m.sd_dir);
  c.diffusion = std::make_unique<nn::StableDiffusionInpaint>(nn::StableDiffusionInpaint::load(
      m.sd_dir, {.scheduler = c.config.text("imagine.diffusion.scheduler"), .dtype = dtype, .variant = m.variant,
                 .device = device}));
  c.models["sd"] = model_record(m.sd_dir, m);
  c.models["sd"]["variant"] = m.variant;
  log::info("loading the 2D pose model " + m.pose_dir);
  pose2d::EstimatorOptions pose;
  pose.dtype = dtype;
  pose.device = device;
  if (c.config.integer("pose2d.dataset_index") >= 0) pose.dataset_index = c.config.integer("pose2d.dataset_index");
  pose.onnx_input_width = c.config.integer("pose2d.onnx_input_width");
  pose.onnx_input_height = c.config.integer("pose2d.onnx_input_height");
  pose.simcc_score = pose2d::parse_simcc_score(c.config.text("pose2d.simcc_score"), "pose2d.simcc_score");
  c.pose = pose2d::load_estimator(m.pose_dir, pose);
  c.models["pose"] = c.pose->describe();
  if (const auto missing = lift::fit_targets_without_keypoint(c.pose->layout()); !missing.empty()) {
    c.models["pose"]["fit_targets_without_keypoint"] = missing;
    log::warn(fmt::format("the pose model's {} layout has no keypoint for {}: those fitting targets are left out",
                          c.pose->layout(), fmt::join(missing, ", ")));
  }
  const imagine::DiffusionSourceOptions options = imagine::DiffusionSourceOptions::from_config(c.config);
  if (!m.clip_dir.empty()) {
    log::info("loading the CLIP model " + m.clip_dir);
    c.clip = std::make_unique<nn::ClipScorer>(nn::ClipScorer::load(m.clip_dir, dtype, device));
    c.clip_prompt = imagine::clip_prompt(options.prompts.prefix, request.prompt);
    c.models["clip"] = model_record(m.clip_dir, m);
  }
  c.source = std::make_unique<imagine::DiffusionSource>(*c.diffusion, options, c.models["sd"]);
}

}  // namespace

json run_inputs(const GenerateRequest& request) {
  json inputs = {{"scene", request.scene}, {"prompt", request.prompt},
                 {"point", {request.point_file.x(), request.point_file.y(), request.point_file.z()}},
                 {"config", digest_text(request.config.to_yaml())}};
  if (request.scene != kBuiltinRoom && fs::exists(request.scene)) inputs["scene_digest"] = digest_file(request.scene);
  inputs["body"] = request.body_file.empty() ? json("stand-in") : json(request.body_file);
  if (!request.body_file.empty() && fs::exists(request.body_file)) inputs["body_digest"] = digest_file(request.body_file);
  if (!request.vposer_file.empty()) {
    inputs["vposer"] = request.vposer_file;
    if (fs::exists(request.vposer_file)) inputs["vposer_digest"] = digest_file(request.vposer_file);
  }
  if (request.models.real()) {
    const ModelSelection& m = request.models;
    inputs["models"] = {{"sd", m.sd_dir}, {"pose", m.pose_dir}, {"clip", m.clip_dir}, {"dtype", m.dtype},
                        {"device", m.device}, {"variant", m.variant}};
  }
  return inputs;
}

RunContext load_run_context(const GenerateRequest& request) {
  check_model_selection(request.models);
  if (request.models.real())  // a config typo fails before the scene is loaded, not after
    pose2d::parse_simcc_score(request.config.text("pose2d.simcc_score"), "pose2d.simcc_score");
  RunContext c;
  c.request = &request;
  c.config = request.config;
  c.scene = load_run_scene(request, c.config);
  c.index = std::make_unique<scene::RayIndex>(c.scene->mesh);
  c.views = views::select_views(*c.scene, *c.index, request.point_file, views::ViewOptions::from_config(c.config));
  log::info(std::to_string(c.views.views.size()) + " views see the point");

  const std::vector<double> box = c.config.numbers("sdf.box_size");
  require(box.size() == 3, "the SDF box needs three sizes",
          {.field = "sdf.box_size", .value = std::to_string(box.size()) + " values", .expected = "[x, y, z] (metres)"});
  log::info("building the scene SDF around the point");
  c.sdf_grid = scene::build_sdf(*c.index, c.views.point_world, Eigen::Vector3d(box[0], box[1], box[2]),
                                c.config.number("sdf.voxel_size"), scene::parse_sign_method(c.config.text("sdf.sign")),
                                float(c.config.number("sdf.sign_reach")));
  c.sdf = std::make_unique<scene::SdfTensor>(c.sdf_grid, c10::kCPU);

  c.model = load_run_body(request, c.config, c.body_description);
  if (!request.vposer_file.empty()) c.vposer = body::Vposer::load(request.vposer_file, {.dtype = c.model->data().dtype()});

  c.render = render::RenderSettings::from_config(c.config);
  c.renderer = std::make_unique<render::Renderer>(*c.index, std::vector<render::Appearance>{render::Appearance::of_scene(*c.scene)});

  if (request.models.real()) {
    load_real_models(c, request);
    return c;
  }
  imagine::TemplateOptions options = imagine::TemplateOptions::from_config(c.config);
  // A person placed at the point faces the cameras that look at it, unless the scene says otherwise (the
  // placement tries other yaws and keeps those the scene supports best). The hint is snapped to the nearest of the
  // world's eight compass directions: furniture mostly stands square to the walls, and the placement's 45-degree
  // yaw steps then hit the direction a chair or bed faces.
  Eigen::Vector3d mean_eye = Eigen::Vector3d::Zero();
  for (const views::View& view : c.views.views) mean_eye += view.camera.eye;
  const Eigen::Vector3d towards = mean_eye / double(c.views.views.size()) - c.views.point_world;
  if (Eigen::Vector2d(towards.x(), towards.y()).norm() > 1e-6) {
    const double step = std::numbers::pi / 4.0;
    const double yaw = std::round(std::atan2(towards.y(), towards.x()) / step) * step;
    options.direction_hint = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  }
  options.render = c.render;
  c.source = std::make_unique<imagine::TemplateSource>(*c.model, request.prompt, std::move(options));
  return c;
}

}  // namespace genzi::pipeline
