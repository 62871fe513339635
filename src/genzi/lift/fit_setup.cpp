#include "genzi/lift/fit_setup.h"

#include <torch/types.h>
#include <torch/utils.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <fmt/format.h>

#include <map>

#include "genzi/body/initial_state.h"
#include "genzi/body/rotations.h"
#include "genzi/core/error.h"
#include "genzi/lift/skeleton_overlay.h"
#include "genzi/lift/triangulation.h"
#include "genzi/scene/ray_index.h"

namespace genzi::lift {

AcceptanceRule acceptance_rule(const Config& config) {
  return {.score_thresh = config.number("keypoints.score_thresh"), .min_joints = config.integer("keypoints.min_joints")};
}

AcceptedViews accept_views(const views::ViewSet& views, const body::KeypointLayout& layout,
                           const KeypointHypothesis& hypothesis, const AcceptanceRule& rule, const std::string& source) {
  std::map<int, const views::View*> by_id;
  for (const views::View& view : views.views) by_id[view.id] = &view;
  std::map<int, ViewTargets> accepted;
  AcceptedViews out;
  for (const ViewKeypoints& keypoints : hypothesis.views) {
    const auto found = by_id.find(keypoints.view);
    require(found != by_id.end(), "keypoints for a view that views.json does not have",
            {.file = source, .field = "hypothesis " + std::to_string(hypothesis.id),
             .value = "view " + std::to_string(keypoints.view), .expected = "a view id of views.json"});
    const ViewTargets targets = fit_targets(layout, keypoints, found->second->camera.width);
    if (accept_view(targets, rule)) {
      accepted.emplace(keypoints.view, targets);
    } else {
      out.dropped.push_back(keypoints.view);
    }
  }
  for (const views::View& view : views.views) {
    const auto it = accepted.find(view.id);
    if (it == accepted.end()) continue;
    out.targets.push_back(it->second);
    out.cameras.push_back(view.camera);
  }
  return out;
}

namespace {

Eigen::Vector3d mean_eye_of(const views::ViewSet& views) {
  require(!views.views.empty(), "no views to start a fit from", {.field = "views", .expected = "at least one view"});
  Eigen::Vector3d mean_eye = Eigen::Vector3d::Zero();
  for (const views::View& view : views.views) mean_eye += view.camera.eye;
  return mean_eye / double(views.views.size());
}

}  // namespace

FitState reference_start(const Eigen::Vector3d& mean_eye, const Eigen::Vector3d& point_world, const Config& config,
                         body::PoseSpace space, int64_t num_betas) {
  const std::vector<double> angles = config.numbers("lift.placement_angles");
  const Eigen::Matrix3d r0 = body::placement_rotation(config.text("lift.placement_axes"), angles);
  return FitState::initial(0.5 * (mean_eye + point_world), r0, space, num_betas);
}

FitState reference_start(const views::ViewSet& views, const Config& config, body::PoseSpace space, int64_t num_betas) {
  return reference_start(mean_eye_of(views), views.point_world, config, space, num_betas);
}

FitStart fit_start(const body::BodyModel& model, const Config& config, const Eigen::Vector3d& mean_eye,
                   const Eigen::Vector3d& point_world, const std::vector<geometry::Camera>& cameras,
                   const std::vector<ViewTargets>& targets, body::PoseSpace space) {
  const int64_t num_betas = model.options().num_betas;
  const std::string method = config.text("lift.init");
  require(method == "reference" || method == "triangulated", "unknown fit start",
          {.field = "lift.init", .value = method, .expected = "triangulated or reference"});
  FitStart start{reference_start(mean_eye, point_world, config, space, num_betas), "reference",
                 "halfway between the cameras and the point (spec §2.5)"};
  if (method == "reference") return start;

  TriangulationOptions options;
  options.score_thresh = config.number("keypoints.score_thresh");
  const auto triangulated = triangulate_targets(cameras, targets, options);
  // The model's rest joints of the torso targets, and where the views put them.
  const auto joints = fit_target_joints();
  const at::Tensor rest = [&] {
    torch::NoGradGuard no_grad;
    return model.forward(body::BodyParams{}).joints[0].to(torch::kCPU, torch::kDouble).contiguous();
  }();
  const auto r = rest.accessor<double, 2>();
  std::vector<Eigen::Vector3d> from, to;
  int lower = 0, upper = 0;  // of pelvis and hips (targets 0-2), of neck and shoulders (3-5)
  for (int k = 0; k < kNumTorsoTargets; ++k) {
    if (!triangulated[std::size_t(k)]) continue;
    const int64_t j = joints[std::size_t(k)];
    from.emplace_back(r[j][0], r[j][1], r[j][2]);
    to.push_back(triangulated[std::size_t(k)]->position);
    ++(k < 3 ? lower : upper);
  }
  // Pelvis and hips alone (or neck and shoulders alone) lie on about one line (COCO's pelvis and neck are exact
  // midpoints), which leaves the rotation about that line undetermined.
  if (from.size() < 3 || lower == 0 || upper == 0) {
    start.detail = fmt::format("the reference's start: only {} of the {} torso targets triangulated ({} of pelvis "
                               "and hips, {} of neck and shoulders)",
                               from.size(), kNumTorsoTargets, lower, upper);
    return start;
  }
  Eigen::Matrix3Xd src(3, Eigen::Index(from.size())), dst(3, Eigen::Index(to.size()));
  for (std::size_t i = 0; i < from.size(); ++i) src.col(Eigen::Index(i)) = from[i], dst.col(Eigen::Index(i)) = to[i];
  const Eigen::Matrix3Xd centred = dst.colwise() - dst.rowwise().mean();
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  if (spread(1) < kMinTorsoSpread * spread(0)) {
    start.detail = fmt::format("the reference's start: the triangulated torso targets lie nearly on one line "
                               "(singular values {:.3f}, {:.3f} m)", spread(0), spread(1));
    return start;
  }
  const Eigen::Matrix4d aligned = Eigen::umeyama(src, dst, /*with_scaling=*/false);
  const Eigen::Matrix3d rotation = aligned.topLeftCorner<3, 3>();
  const Eigen::Vector3d rest_pelvis(r[0][0], r[0][1], r[0][2]);
  // SMPL-X rotates about the rest pelvis and then adds transl: R (x - J0) + J0 + transl = R x + t.
  const Eigen::Vector3d transl = rotation * rest_pelvis + aligned.topRightCorner<3, 1>() - rest_pelvis;
  const Eigen::Vector3d pelvis = rest_pelvis + transl;
  if ((pelvis - point_world).norm() > kTriangulatedStartReach) {
    start.detail = fmt::format("the reference's start: the triangulated pelvis lies {:.2f} m from the point",
                               (pelvis - point_world).norm());
    return start;
  }
  start.state = FitState::initial(transl, rotation, space, num_betas);
  start.method = "triangulated";
  start.detail = fmt::format("{} of {} torso targets triangulated; pelvis at ({:.3f}, {:.3f}, {:.3f})", from.size(),
                             kNumTorsoTargets, pelvis.x(), pelvis.y(), pelvis.z());
  return start;
}

FitStart fit_start(const body::BodyModel& model, const Config& config, const views::ViewSet& views,
                   const AcceptedViews& accepted, body::PoseSpace space) {
  return fit_start(model, config, mean_eye_of(views), views.point_world, accepted.cameras, accepted.targets, space);
}

body::BodyParams state_params(const body::BodyModel& model, const body::Vposer* vposer, const FitState& state) {
  torch::NoGradGuard no_grad;
  const at::TensorOptions to = model.data().v_template.options();
  const auto row = [&](const std::vector<double>& values) {
    return torch::tensor(values, torch::kDouble).reshape({1, int64_t(values.size())}).to(to);
  };
  const Eigen::Vector3d& t = state.transl;
  body::BodyParams params;
  params.transl = row({t.x(), t.y(), t.z()});
  params.global_orient = body::matrix_to_axis_angle(
      body::rotation_6d_to_matrix(row({state.global_orient_6d.begin(), state.global_orient_6d.end()})));
  params.body_pose = vposer ? vposer->decode(row(state.pose)).pose_body.reshape({1, body::kVposerPoseDim}) : row(state.pose);
  params.betas = row(state.betas);
  return params;
}

body::BodyOutput state_body(const body::BodyModel& model, const body::Vposer* vposer, const FitState& state) {
  torch::NoGradGuard no_grad;
  return model.forward(state_params(model, vposer, state));
}

std::vector<Eigen::Vector3f> vertex_list(const at::Tensor& vertices) {
  const at::Tensor v = vertices.detach().to(torch::kCPU, torch::kFloat).contiguous();
  const auto a = v.accessor<float, 2>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(std::size_t(v.size(0)));
  for (int64_t i = 0; i < v.size(0); ++i) out.emplace_back(a[i][0], a[i][1], a[i][2]);
  return out;
}

std::vector<Eigen::Vector3d> joint_list(const at::Tensor& joints, int64_t count) {
  const at::Tensor j = joints.detach().to(torch::kCPU, torch::kDouble).contiguous();
  const auto a = j.accessor<double, 2>();
  std::vector<Eigen::Vector3d> out;
  for (int64_t i = 0; i < std::min<int64_t>(count, j.size(0)); ++i) out.emplace_back(a[i][0], a[i][1], a[i][2]);
  return out;
}

scene::TriangleMesh body_triangle_mesh(const at::Tensor& vertices, const body::BodyModel& model) {
  scene::TriangleMesh mesh;
  mesh.positions = vertex_list(vertices);
  const at::Tensor faces = model.faces().to(torch::kCPU, torch::kInt64).contiguous();
  const auto f = faces.accessor<int64_t, 2>();
  for (int64_t i = 0; i < faces.size(0); ++i) {
    mesh.faces.push_back({std::uint32_t(f[i][0]), std::uint32_t(f[i][1]), std::uint32_t(f[i][2])});
  }
  return mesh;
}

void write_fit_overlays(const std::filesystem::path& dir, const render::Renderer& scene,
                        const render::RenderSettings& settings, const AcceptedViews& accepted, const BodyFit& fit,
                        const body::BodyModel& model) {
  const scene::TriangleMesh mesh = body_triangle_mesh(fit.vertices, model);
  const scene::RayIndex body(mesh);
  std::vector<OverlayView> overlays;
  for (std::size_t i = 0; i < accepted.targets.size(); ++i) {
    overlays.push_back({.view = accepted.targets[i].view, .camera = accepted.cameras[i], .targets = &accepted.targets[i],
                        .target_scale = double(accepted.cameras[i].width), .weight = fit.view_weights[i]});
  }
  const std::vector<int64_t>& parents = model.data().parent_list;
  const std::vector<Eigen::Vector3d> joints = joint_list(fit.joints, int64_t(parents.size()));
  write_skeleton_overlays(dir, scene, &body, settings, overlays, joints, parents);
}

}  // namespace genzi::lift
