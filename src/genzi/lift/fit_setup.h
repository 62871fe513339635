#pragma once
// What every caller of fit_body needs around it (`genzi fit` and the generate pipeline): the views a hypothesis
// is fitted on, the reference's start, and the body and mesh of a fitted state.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/body/keypoint_tables.h"
#include "genzi/body/vposer.h"
#include "genzi/core/config.h"
#include "genzi/lift/fit.h"
#include "genzi/lift/keypoints.h"
#include "genzi/render/renderer.h"
#include "genzi/render/settings.h"
#include "genzi/scene/mesh.h"
#include "genzi/views/view_set.h"

namespace genzi::lift {

struct AcceptedViews {
  std::vector<ViewTargets> targets;  // accepted, in ViewSet order
  std::vector<geometry::Camera> cameras;
  std::vector<int> dropped;          // view ids with too few detected keypoints
};

// The views of `hypothesis` that pass the acceptance rule (spec §5.5). Throws genzi::Error (naming `source`,
// the keypoints' file) for keypoints of a view the ViewSet does not have.
AcceptedViews accept_views(const views::ViewSet& views, const body::KeypointLayout& layout,
                           const KeypointHypothesis& hypothesis, const AcceptanceRule& rule, const std::string& source);

AcceptanceRule acceptance_rule(const Config& config);  // keypoints.score_thresh, keypoints.min_joints

// The reference's start (spec §2.5): halfway between the mean eye and the point, the placement rotation of
// lift.placement_axes / lift.placement_angles, z0 or a zero pose, zero betas.
FitState reference_start(const views::ViewSet& views, const Config& config, body::PoseSpace space, int64_t num_betas);
FitState reference_start(const Eigen::Vector3d& mean_eye, const Eigen::Vector3d& point_world, const Config& config,
                         body::PoseSpace space, int64_t num_betas);

// Where a fit without a prior starts (lift.init):
//   reference     the reference's start above;
//   triangulated  genzi's: the torso targets (pelvis, hips, neck, shoulders) are triangulated across the views
//                 (triangulation.h), and the model's rest torso is aligned to them by a rotation about the rest
//                 pelvis (as SMPL-X applies global_orient) and a translation; pose z0 or zero, zero betas. The
//                 reference's start stands in when fewer than 3 torso targets triangulate, when they are all
//                 of the pelvis and hips or all of the neck and shoulders, when they lie nearly on one line
//                 (the second singular value of their spread under kMinTorsoSpread of the first), or when the
//                 pelvis lands more than kTriangulatedStartReach from the point.
// The reference's start leaves the body between the cameras and the point, facing a fixed direction, and the
// robust 2D terms can then settle at a wrong depth or facing (the lifting benchmark's stairs cases).
inline constexpr double kTriangulatedStartReach = 2.0;  // m
inline constexpr double kMinTorsoSpread = 0.1;
struct FitStart {
  FitState state;
  std::string method;  // "reference" | "triangulated"
  std::string detail;  // why, and what was triangulated
};
FitStart fit_start(const body::BodyModel& model, const Config& config, const Eigen::Vector3d& mean_eye,
                   const Eigen::Vector3d& point_world, const std::vector<geometry::Camera>& cameras,
                   const std::vector<ViewTargets>& targets, body::PoseSpace space);
FitStart fit_start(const body::BodyModel& model, const Config& config, const views::ViewSet& views,
                   const AcceptedViews& accepted, body::PoseSpace space);

// The body of a state, posed as the fit poses it: 6D orientation, VPoser-decoded (vposer given) or axis-angle
// body pose, mean hands. No gradients.
body::BodyParams state_params(const body::BodyModel& model, const body::Vposer* vposer, const FitState& state);
body::BodyOutput state_body(const body::BodyModel& model, const body::Vposer* vposer, const FitState& state);

// A (V, 3) vertex tensor and the model's faces as a TriangleMesh (float, CPU), for ray casting and export.
scene::TriangleMesh body_triangle_mesh(const at::Tensor& vertices, const body::BodyModel& model);
std::vector<Eigen::Vector3f> vertex_list(const at::Tensor& vertices);
// The first `count` rows of a (J, 3) joint tensor.
std::vector<Eigen::Vector3d> joint_list(const at::Tensor& joints, int64_t count);

// Skeleton overlays (skeleton_overlay.h) of a fit on its accepted views, with the fitted body composited in:
// dir/overlay_view{NNN}.png.
void write_fit_overlays(const std::filesystem::path& dir, const render::Renderer& scene,
                        const render::RenderSettings& settings, const AcceptedViews& accepted, const BodyFit& fit,
                        const body::BodyModel& model);

}  // namespace genzi::lift
