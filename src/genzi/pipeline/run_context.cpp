#include "genzi/pipeline/run_context.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/imagine/template_source.h"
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
  return inputs;
}

RunContext load_run_context(const GenerateRequest& request) {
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
