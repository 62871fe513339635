#include <cmath>
#include <string>

#include "genzi/body/initial_state.h"
#include "genzi/core/error.h"
#include "genzi/lift/fit.h"

namespace genzi::lift {
namespace {

void check(bool ok, const char* key, double value, const char* expected) {
  require(ok, "config value out of range", {.field = key, .value = std::to_string(value), .expected = expected});
}

}  // namespace

FitOptions FitOptions::from_config(const Config& config, int stage) {
  FitOptions o;
  o.schedule = schedule_from_config(config, stage);
  o.weight_decay = config.number("lift.weight_decay");
  o.view_count_tau = config.integer("lift.view_count_tau");
  o.joint2d_rho = config.number("lift.joint2d_rho");
  o.beta0_weight = config.number("lift.beta0_weight");
  o.scene_intersect_thresh = config.number("lift.scene_intersect_thresh");
  o.joint3d_rho = config.number("lift.joint3d_rho");
  o.learn_view_weights = config.flag("lift.learn_view_weights");
  o.log_every = config.integer("lift.log_every");
  o.self_penetration.max_collisions = config.integer("lift.self_intersect.max_collisions");
  o.self_penetration.sigma = config.number("lift.self_intersect.sigma");
  o.self_penetration.linear_max = config.number("lift.self_intersect.linear_max");
  o.self_penetration.filter_adjacent_parts = config.flag("lift.self_intersect.filter_adjacent_parts");

  check(o.weight_decay >= 0 && o.weight_decay < 1, "lift.weight_decay", o.weight_decay, "in [0, 1)");
  check(o.view_count_tau >= 1, "lift.view_count_tau", o.view_count_tau, ">= 1");
  check(o.joint2d_rho > 0, "lift.joint2d_rho", o.joint2d_rho, "> 0");
  check(o.beta0_weight >= 0, "lift.beta0_weight", o.beta0_weight, ">= 0");
  check(std::isfinite(o.scene_intersect_thresh) && std::abs(o.scene_intersect_thresh) < 1,
        "lift.scene_intersect_thresh", o.scene_intersect_thresh, "a margin in metres, |theta| < 1");
  check(o.joint3d_rho > 0, "lift.joint3d_rho", o.joint3d_rho, "> 0");
  check(o.log_every >= 1, "lift.log_every", o.log_every, ">= 1");
  check(o.self_penetration.max_collisions >= 1, "lift.self_intersect.max_collisions",
        static_cast<double>(o.self_penetration.max_collisions), ">= 1");
  check(o.self_penetration.sigma > 0, "lift.self_intersect.sigma", o.self_penetration.sigma, "> 0");
  check(o.self_penetration.linear_max > o.self_penetration.sigma, "lift.self_intersect.linear_max",
        o.self_penetration.linear_max, "> lift.self_intersect.sigma");
  return o;
}

FitState FitState::initial(const Eigen::Vector3d& transl, const Eigen::Matrix3d& orientation, body::PoseSpace space,
                           int64_t num_betas) {
  FitState s;
  s.transl = transl;
  s.global_orient_6d = {orientation(0, 0), orientation(0, 1), orientation(1, 0),
                        orientation(1, 1), orientation(2, 0), orientation(2, 1)};
  s.pose_space = space;
  if (space == body::PoseSpace::vposer) {
    const auto z0 = body::initial_vposer_latent();
    s.pose.assign(z0.begin(), z0.end());
  } else {
    s.pose.assign(body::kVposerPoseDim, 0.0);
  }
  s.betas.assign(static_cast<std::size_t>(num_betas), 0.0);
  return s;
}

}  // namespace genzi::lift
