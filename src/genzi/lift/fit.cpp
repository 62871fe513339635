#include "genzi/lift/fit.h"

#include <torch/types.h>
#include <torch/utils.h>
#include <torch/optim/adamw.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <fmt/format.h>

#include "genzi/body/priors.h"
#include "genzi/body/rotations.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/core/progress.h"
#include "genzi/lift/energies.h"
#include "genzi/lift/projection.h"

namespace genzi::lift {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

at::Tensor row(const std::vector<double>& values, const at::TensorOptions& options) {
  return torch::tensor(values, torch::TensorOptions().dtype(torch::kFloat64))
      .to(options)
      .reshape({1, static_cast<int64_t>(values.size())});
}

std::vector<double> to_vector(const at::Tensor& t) {
  const at::Tensor flat = t.detach().to(torch::kCPU, torch::kFloat64).contiguous().reshape({-1});
  return {flat.data_ptr<double>(), flat.data_ptr<double>() + flat.numel()};
}

// The learnable tensors, one AdamW each (spec §6.3): the reference's five parameter groups.
struct Parameters {
  at::Tensor transl;       // (1, 3)
  at::Tensor orient_6d;    // (1, 6)
  at::Tensor pose;         // (1, 32) latent or (1, 63) axis-angle
  at::Tensor betas;        // (1, num_betas)
  at::Tensor view_logits;  // (Kv); frozen (no optimiser) with fixed view weights

  at::Tensor& of(ParamGroup group) {
    switch (group) {
      case ParamGroup::transl: return transl;
      case ParamGroup::orient: return orient_6d;
      case ParamGroup::pose: return pose;
      case ParamGroup::betas: return betas;
      case ParamGroup::view_logits: return view_logits;
    }
    return transl;
  }
};

constexpr std::array<ParamGroup, kNumParamGroups> kGroups = {ParamGroup::transl, ParamGroup::orient, ParamGroup::pose,
                                                             ParamGroup::betas, ParamGroup::view_logits};

FitState state_of(Parameters& p, body::PoseSpace space) {
  FitState s;
  const auto t = to_vector(p.transl);
  s.transl = {t[0], t[1], t[2]};
  const auto r = to_vector(p.orient_6d);
  std::copy(r.begin(), r.end(), s.global_orient_6d.begin());
  s.pose_space = space;
  s.pose = to_vector(p.pose);
  s.betas = to_vector(p.betas);
  return s;
}

void validate(const FitInput& in) {
  require(in.model != nullptr, "fit: no body model given", {.field = "model", .expected = "a body model"});
  require(!in.targets.empty(), "fit: no view has accepted keypoints",
          {.field = "targets", .expected = "at least one accepted view"});
  require(in.cameras.size() == in.targets.size(), "fit: one camera per target view is needed",
          {.field = "cameras", .value = std::to_string(in.cameras.size()),
           .expected = std::to_string(in.targets.size()) + " cameras"});
  const std::size_t pose_dim = in.vposer ? body::kVposerLatentDim : body::kVposerPoseDim;
  require(in.init.pose.size() == pose_dim, "fit: initial pose has the wrong size for its pose space",
          {.field = "init.pose", .value = std::to_string(in.init.pose.size()),
           .expected = std::to_string(pose_dim) + (in.vposer ? " VPoser latent values" : " axis-angle values")});
  require(in.init.pose_space == (in.vposer ? body::PoseSpace::vposer : body::PoseSpace::axis_angle),
          "fit: initial state's pose space does not match the VPoser setting",
          {.field = "init.pose_space", .value = std::string(body::pose_space_name(in.init.pose_space)),
           .expected = in.vposer ? "vposer" : "axis_angle"});
  require(static_cast<int64_t>(in.init.betas.size()) == in.model->options().num_betas,
          "fit: initial betas do not match the body model",
          {.field = "init.betas", .value = std::to_string(in.init.betas.size()),
           .expected = std::to_string(in.model->options().num_betas)});
  if (in.joints3d_init)
    require(in.joints3d_init->dim() == 2 && in.joints3d_init->size(1) == 3, "fit: joints3d_init must be (N, 3)",
            {.field = "joints3d_init", .expected = "(N, 3)"});
}

// The rotations of joints 22..54 (jaw, eyes, hands) that the fit never changes: identity for the face and
// the mean hand pose (zero PCA coefficients), as smplx assembles them.
at::Tensor fixed_rotations(const body::BodyModel& model) {
  torch::NoGradGuard no_grad;
  const at::Tensor full = model.full_pose(body::BodyParams{});  // (1, 55, 3) with the hand means
  return body::axis_angle_to_matrix(full.slice(1, 22));           // (1, 33, 3, 3)
}

bool is_log_step(int64_t step, int64_t total, int log_every) {
  return step == 0 || (step + 1) % log_every == 0 || step == total - 1;
}

// Everything one forward pass produces.
struct Evaluation {
  at::Tensor total;
  std::array<at::Tensor, kNumTerms> values;  // undefined when not evaluated
  std::array<double, kNumTerms> weights{};
  at::Tensor view_weights;
  at::Tensor vertices, joints;
  int64_t self_collisions = 0;
};

class Objective {
 public:
  Objective(const FitInput& in, const FitOptions& options)
      : in_(in),
        options_(options),
        tensor_options_(in.model->data().v_template.options()),
        cameras_(in.cameras, tensor_options_),
        fixed_rotations_(fixed_rotations(*in.model)),
        model_(in.model->with_constant_joints(1 + body::kNumBodyJoints, fixed_rotations_)) {
    const auto joints = fit_target_joints();
    target_joints_ = torch::tensor(std::vector<int64_t>(joints.begin(), joints.end()), torch::kInt64)
                         .to(tensor_options_.device());
    const int64_t kv = static_cast<int64_t>(in.targets.size());
    at::Tensor xy = torch::empty({kv, kNumFitTargets, 2}, torch::kFloat64);
    at::Tensor score = torch::empty({kv, kNumFitTargets}, torch::kFloat64);
    auto xa = xy.accessor<double, 3>();
    auto sa = score.accessor<double, 2>();
    for (int64_t i = 0; i < kv; ++i)
      for (int j = 0; j < kNumFitTargets; ++j) {
        xa[i][j][0] = in.targets[i].xy[j].x();
        xa[i][j][1] = in.targets[i].xy[j].y();
        sa[i][j] = in.targets[i].score[j];
      }
    xy = xy.to(tensor_options_);
    score = score.to(tensor_options_);
    torso_xy_ = xy.slice(1, 0, kNumTorsoTargets);
    limb_xy_ = xy.slice(1, kNumTorsoTargets);
    torso_score_ = score.slice(1, 0, kNumTorsoTargets);
    limb_score_ = score.slice(1, kNumTorsoTargets);
    faces_ = in.model->faces();
    if (options.self_penetration.filter_adjacent_parts)
      parts_ = std::make_unique<BodyPartAdjacency>(
          body_part_adjacency(in.model->data().lbs_weights, faces_, in.model->data().parents));
    self_collisions_ = std::make_unique<SelfCollisionDetector>(faces_, options.self_penetration, parts_.get());
    if (in.joints3d_init) joints3d_init_ = in.joints3d_init->to(tensor_options_);
  }

  const at::TensorOptions& tensor_options() const { return tensor_options_; }

  Evaluation evaluate(const Parameters& p, int64_t step, FitTimings& timings) const {
    Evaluation e;
    const Schedule& schedule = options_.schedule;
    for (Term term : kAllTerms) e.weights[static_cast<std::size_t>(term)] = schedule.weight(term, step);
    auto weight = [&](Term term) { return e.weights[static_cast<std::size_t>(term)]; };
    auto active = [&](Term term) { return weight(term) > 0; };

    auto start = Clock::now();
    const at::Tensor orient = body::rotation_6d_to_matrix(p.orient_6d).unsqueeze(1);  // (1, 1, 3, 3)
    at::Tensor body_rotations, body_axis_angle;
    if (in_.vposer) {
      const body::VposerPose decoded = in_.vposer->decode(p.pose);
      body_rotations = decoded.pose_body_matrot;
      body_axis_angle = decoded.pose_body;
    } else {
      body_axis_angle = p.pose.reshape({1, body::kVposerNumJoints, 3});
      body_rotations = body::axis_angle_to_matrix(body_axis_angle);
    }
    const at::Tensor rotations = torch::cat({orient, body_rotations, fixed_rotations_}, 1);
    const body::BodyOutput out = model_.forward_rotations(rotations, p.betas, {}, p.transl);
    e.vertices = out.vertices[0];
    e.joints = out.joints[0];
    timings.body_s += seconds_since(start);

    start = Clock::now();
    e.view_weights = options_.learn_view_weights ? torch::sigmoid(p.view_logits)
                                                 : torch::ones({static_cast<int64_t>(in_.targets.size())},
                                                               tensor_options_);
    const at::Tensor projected = cameras_.project(e.joints.index_select(0, target_joints_));  // (Kv, 17, 2)
    auto set = [&](Term term, at::Tensor value) { e.values[static_cast<std::size_t>(term)] = std::move(value); };

    const int64_t kv = static_cast<int64_t>(in_.targets.size());
    if (active(Term::view_count) && options_.learn_view_weights && kv >= options_.view_count_tau)
      set(Term::view_count, view_count_energy(e.view_weights, options_.view_count_tau));
    if (active(Term::joint2d_torso))
      set(Term::joint2d_torso, joint2d_energy(projected.slice(1, 0, kNumTorsoTargets), torso_xy_, torso_score_,
                                              e.view_weights, options_.joint2d_rho));
    if (active(Term::joint2d_limb))
      set(Term::joint2d_limb, joint2d_energy(projected.slice(1, kNumTorsoTargets), limb_xy_, limb_score_,
                                             e.view_weights, options_.joint2d_rho));
    if (active(Term::pose_prior))
      set(Term::pose_prior,
          in_.vposer ? body::vposer_latent_prior(p.pose).squeeze(0) : body::axis_angle_pose_prior(p.pose).squeeze(0));
    if (active(Term::betas)) set(Term::betas, body::betas_prior(p.betas, options_.beta0_weight).squeeze(0));
    if (in_.sdf && (active(Term::scene_intersect) || active(Term::scene_nocontact))) {
      const SceneEnergies scene = scene_energies(in_.sdf->sample(e.vertices), options_.scene_intersect_thresh);
      if (active(Term::scene_intersect)) set(Term::scene_intersect, scene.intersect);
      if (active(Term::scene_nocontact)) set(Term::scene_nocontact, scene.nocontact);
    }
    if (active(Term::angle)) set(Term::angle, body::angle_prior(body_axis_angle).squeeze(0));
    if (active(Term::floating)) set(Term::floating, floating_energy(p.transl, in_.interaction_point.z()));
    if (active(Term::joint3d) && joints3d_init_.defined())
      set(Term::joint3d, joint3d_energy(e.joints.slice(0, 0, joints3d_init_.size(0)), joints3d_init_,
                                        options_.joint3d_rho));
    timings.energies_s += seconds_since(start);

    if (active(Term::self_intersect)) {
      start = Clock::now();
      const SelfCollisions collisions = self_collisions_->detect(e.vertices.detach());
      timings.self_detect_s += seconds_since(start);
      start = Clock::now();
      e.self_collisions = collisions.pairs.size(0);
      set(Term::self_intersect,
          self_penetration_energy(e.vertices, faces_, collisions.pairs.to(faces_.device()), options_.self_penetration));
      timings.self_energy_s += seconds_since(start);
    }

    e.total = torch::zeros({}, tensor_options_);
    for (Term term : kAllTerms) {
      const at::Tensor& value = e.values[static_cast<std::size_t>(term)];
      if (value.defined()) e.total = e.total + weight(term) * value;
    }
    return e;
  }

 private:
  const FitInput& in_;
  const FitOptions& options_;
  at::TensorOptions tensor_options_;
  CameraStack cameras_;
  at::Tensor fixed_rotations_;
  body::BodyModel model_;  // the input model with those rotations constant
  at::Tensor target_joints_;
  at::Tensor torso_xy_, limb_xy_, torso_score_, limb_score_;
  at::Tensor faces_;
  std::unique_ptr<BodyPartAdjacency> parts_;
  // Detection is stateful (it reuses candidate pairs between steps) but does not change what a step computes.
  std::unique_ptr<SelfCollisionDetector> self_collisions_;
  at::Tensor joints3d_init_;
};

// The first term whose value is NaN or Inf, as "term <name> is <value> at step <n>".
std::optional<std::string> non_finite_term(const Evaluation& e, int64_t step) {
  for (Term term : kAllTerms) {
    const at::Tensor& value = e.values[static_cast<std::size_t>(term)];
    if (!value.defined()) continue;
    const double v = value.item<double>();
    if (!std::isfinite(v)) return fmt::format("term {} is {} at step {}", term_name(term), v, step);
  }
  return std::nullopt;
}

TraceEntry trace_entry(const Evaluation& e, int64_t step) {
  TraceEntry t;
  t.step = step;
  t.total = e.total.item<double>();
  for (std::size_t i = 0; i < kNumTerms; ++i) {
    t.value[i] = e.values[i].defined() ? e.values[i].item<double>() : std::numeric_limits<double>::quiet_NaN();
    t.weight[i] = e.weights[i];
  }
  t.view_weights = to_vector(e.view_weights);
  t.self_collisions = e.self_collisions;
  return t;
}

bool gradients_finite(const Parameters& p) {
  for (const at::Tensor* t : {&p.transl, &p.orient_6d, &p.pose, &p.betas}) {
    const at::Tensor& g = t->grad();
    if (g.defined() && !torch::isfinite(g).all().item<bool>()) return false;
  }
  return true;
}

}  // namespace

BodyFit fit_body(const FitInput& in, const FitOptions& options) {
  validate(in);
  options.schedule.validate("lift options");
  const auto fit_start = Clock::now();
  const Objective objective(in, options);
  const at::TensorOptions& to = objective.tensor_options();
  const int64_t kv = static_cast<int64_t>(in.targets.size());

  Parameters p;
  p.transl = row({in.init.transl.x(), in.init.transl.y(), in.init.transl.z()}, to).requires_grad_(true);
  p.orient_6d = row({in.init.global_orient_6d.begin(), in.init.global_orient_6d.end()}, to).requires_grad_(true);
  p.pose = row(in.init.pose, to).requires_grad_(true);
  p.betas = row(in.init.betas, to).requires_grad_(true);
  p.view_logits = torch::zeros({kv}, to).requires_grad_(options.learn_view_weights);

  // One AdamW per group, PyTorch's defaults with decoupled weight decay (spec §6.3). With lr = 0 AdamW still
  // updates the moments and the step count, as the reference's frozen view logits need.
  std::array<std::unique_ptr<torch::optim::AdamW>, kNumParamGroups> optimisers;
  for (ParamGroup group : kGroups) {
    if (group == ParamGroup::view_logits && !options.learn_view_weights) continue;
    auto adamw = torch::optim::AdamWOptions(options.schedule.learning_rate(group, 0))
                     .betas({0.9, 0.999})
                     .eps(1e-8)
                     .weight_decay(options.weight_decay)
                     .amsgrad(false);
    optimisers[static_cast<std::size_t>(group)] =
        std::make_unique<torch::optim::AdamW>(std::vector<at::Tensor>{p.of(group)}, adamw);
  }

  BodyFit fit;
  const body::PoseSpace space = in.vposer ? body::PoseSpace::vposer : body::PoseSpace::axis_angle;
  const int64_t total = options.schedule.total_steps();
  Progress progress("fit", total);
  for (int64_t step = 0; step < total; ++step) {
    for (ParamGroup group : kGroups) {
      auto& optimiser = optimisers[static_cast<std::size_t>(group)];
      if (!optimiser) continue;
      static_cast<torch::optim::AdamWOptions&>(optimiser->param_groups()[0].options())
          .lr(options.schedule.learning_rate(group, step));
    }
    // PyTorch 2's zero_grad(set_to_none=True): a parameter without a gradient this step is left alone.
    for (ParamGroup group : kGroups) p.of(group).mutable_grad() = at::Tensor();

    const Evaluation e = objective.evaluate(p, step, fit.timings);
    if (!std::isfinite(e.total.item<double>())) {
      fit.failure = non_finite_term(e, step).value_or(fmt::format("the total energy is not finite at step {}", step));
      log::warn("fit stopped: " + *fit.failure + "; keeping the parameters of the last good step");
      break;
    }
    if (is_log_step(step, total, options.log_every)) fit.trace.push_back(trace_entry(e, step));

    auto start = Clock::now();
    if (e.total.requires_grad()) e.total.backward();
    fit.timings.backward_s += seconds_since(start);

    start = Clock::now();
    if (gradients_finite(p)) {
      for (auto& optimiser : optimisers)
        if (optimiser) optimiser->step();
    } else {
      ++fit.skipped_steps;
      log::debug(fmt::format("fit: non-finite gradient at step {}, no parameter updated", step));
    }
    fit.timings.step_s += seconds_since(start);
    fit.steps_done = step + 1;
    progress.advance();
  }
  progress.finish();

  torch::NoGradGuard no_grad;
  fit.state = state_of(p, space);
  FitTimings unused;
  const Evaluation final_eval = objective.evaluate(p, std::max<int64_t>(fit.steps_done - 1, 0), unused);
  fit.vertices = final_eval.vertices.detach();
  fit.joints = final_eval.joints.detach();
  fit.view_weights = to_vector(final_eval.view_weights);
  for (const ViewTargets& t : in.targets) fit.view_ids.push_back(t.view);

  at::Tensor body_pose;
  if (in.vposer) {
    body_pose = in.vposer->decode(p.pose.detach()).pose_body.reshape({1, body::kVposerPoseDim});
  } else {
    body_pose = p.pose.detach().clone();
  }
  fit.params.global_orient = body::matrix_to_axis_angle(body::rotation_6d_to_matrix(p.orient_6d.detach()));
  fit.params.body_pose = body_pose;
  fit.params.betas = p.betas.detach().clone();
  fit.params.transl = p.transl.detach().clone();
  fit.timings.total_s = seconds_since(fit_start);
  return fit;
}

}  // namespace genzi::lift
