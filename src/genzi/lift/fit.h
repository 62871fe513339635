#pragma once
// The robust view-weighted multi-view fit of SMPL-X to 2D keypoints (reference-spec §6): five AdamW groups
// (translation, 6D orientation, VPoser latent or axis-angle pose, betas, view logits) over the staged schedule
// (schedule.h), with every energy of §6.5. One call fits one hypothesis.
#include <ATen/core/Tensor.h>
#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/body/pose_space.h"
#include "genzi/body/vposer.h"
#include "genzi/geometry/camera.h"
#include "genzi/lift/keypoints.h"
#include "genzi/lift/schedule.h"
#include "genzi/lift/self_penetration.h"
#include "genzi/lift/terms.h"
#include "genzi/scene/sdf_torch.h"

namespace genzi::lift {

struct FitOptions {
  Schedule schedule;
  double weight_decay = 0.01;           // AdamW's, on every group (the reference's PyTorch default)
  int view_count_tau = 3;               // loss.inpaint_min_views
  double joint2d_rho = 0.2;             // loss.joint2d_rho
  double beta0_weight = 0.5;            // loss.beta0_weight
  double scene_intersect_thresh = -0.01;  // loss.scene_intersect_thresh (m)
  double joint3d_rho = 1.0;             // loss.joint3d_rho
  SelfPenetrationOptions self_penetration;
  bool learn_view_weights = true;       // false: every w = 1 and no view-count term (the "w/o VC" ablation)
  int log_every = 50;                   // trace at steps 0, 49, 99, ..., last

  // lift.* of the config, for stage 0 or 1.
  static FitOptions from_config(const Config& config, int stage);
};

// The optimised parameters in the reference's parameterisation (params.pth).
struct FitState {
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();
  std::array<double, 6> global_orient_6d{};  // [R00, R01, R10, R11, R20, R21]
  body::PoseSpace pose_space = body::PoseSpace::vposer;
  std::vector<double> pose;                  // 32 latent or 63 axis-angle
  std::vector<double> betas;                 // num_betas of the model options

  // The reference's start (spec §2.5, §6.2): transl t0, R0 from the placement rotation, z0 (or a zero pose),
  // zero betas.
  static FitState initial(const Eigen::Vector3d& transl, const Eigen::Matrix3d& orientation, body::PoseSpace space,
                          int64_t num_betas);
};

struct FitInput {
  const body::BodyModel* model = nullptr;    // required
  const body::Vposer* vposer = nullptr;      // the pose space is vposer iff given
  std::vector<geometry::Camera> cameras;     // one per target view, same order as targets
  std::vector<ViewTargets> targets;          // accepted views only
  const scene::SdfTensor* sdf = nullptr;     // scene terms are skipped without it
  FitState init;
  std::optional<at::Tensor> joints3d_init;   // (127, 3) for the joint3d term (a prior's joints)
  Eigen::Vector3d interaction_point = Eigen::Vector3d::Zero();  // for the floating term
};

struct TraceEntry {
  int64_t step = 0;
  double total = 0;
  std::array<double, kNumTerms> value{};   // unweighted; NaN for a term not evaluated at this step
  std::array<double, kNumTerms> weight{};
  std::vector<double> view_weights;        // sigmoid(logits) before this step's update
  int64_t self_collisions = 0;
};

struct FitTimings {
  double total_s = 0;
  double body_s = 0;          // VPoser decode + SMPL-X forward
  double energies_s = 0;      // projection, 2D, priors, SDF terms
  double self_detect_s = 0;   // collision detection
  double self_energy_s = 0;
  double backward_s = 0;
  double step_s = 0;          // AdamW
};

struct BodyFit {
  FitState state;
  body::BodyParams params;                 // the final forward's inputs (axis-angle), for export
  at::Tensor vertices;                     // (V, 3)
  at::Tensor joints;                       // (127, 3)
  std::vector<int> view_ids;
  std::vector<double> view_weights;        // final sigmoid(logits), or 1 with fixed weights
  std::vector<TraceEntry> trace;
  FitTimings timings;
  int64_t steps_done = 0;
  int64_t skipped_steps = 0;               // non-finite gradients: no optimiser stepped (spec §1.3)
  // Set when a term became NaN or Inf: "term <name> is <value> at step <n>". The state is then the last
  // good one (before that step).
  std::optional<std::string> failure;
};

// Runs the whole schedule. Progress is logged. Throws genzi::Error for malformed inputs (no model, camera and
// target counts that differ, no views).
BodyFit fit_body(const FitInput& input, const FitOptions& options);

}  // namespace genzi::lift
