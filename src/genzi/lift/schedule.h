#pragma once
// The reference's optimisation schedule (spec §6.3, §6.4, §6.6): sub-stages of fixed length (4 x 400), per
// parameter group a piecewise-constant learning rate per sub-stage, and per energy term 5 knots whose linear
// ramps span the sub-stages. For sub-stage k and local step j of n, weight = w_k + (w_{k+1} - w_k) j / n: it
// starts exactly at w_k and never reaches w_{k+1}. A term with weight <= 0 at a step is not evaluated.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "genzi/core/config.h"
#include "genzi/lift/terms.h"

namespace genzi::lift {

// The five AdamW parameter groups, one optimiser each.
enum class ParamGroup { transl, orient, pose, betas, view_logits };
inline constexpr std::size_t kNumParamGroups = 5;
inline constexpr std::array<ParamGroup, kNumParamGroups> kAllParamGroups = {
    ParamGroup::transl, ParamGroup::orient, ParamGroup::pose, ParamGroup::betas, ParamGroup::view_logits};
// "transl", "orient", ... (the config key under lift.lrs).
std::string_view param_group_name(ParamGroup group);

struct Schedule {
  std::vector<int64_t> substage_steps;                              // e.g. {400, 400, 400, 400}
  std::array<std::vector<double>, kNumParamGroups> learning_rates;  // one per sub-stage, by ParamGroup
  std::array<std::vector<double>, kNumTerms> weight_knots;          // substages + 1 knots, by Term

  int64_t total_steps() const;
  // Sub-stage of a global step in [0, total_steps()); throws genzi::Error outside.
  int64_t substage(int64_t step) const;
  // Both assume validate() passed (schedule_from_config validates); a list of the wrong length throws.
  double weight(Term term, int64_t step) const;
  double learning_rate(ParamGroup group, int64_t step) const;
  // Throws genzi::Error naming `origin` and the offending member (substage_steps, learning_rates.<group>,
  // weight_knots.<term>) when the lists' lengths disagree, a step count is < 1 or a value is negative or not
  // finite.
  void validate(const std::string& origin) const;
};

// The schedule of stage `stage` (0: the initial fit, 1: refinement) from lift.steps, lift.lrs.* and
// lift.weights.stage<N>.* (configs/default.yaml holds the reference's Sketchfab values). Errors name the
// config key; stage must be 0 or 1.
Schedule schedule_from_config(const Config& config, int stage);

}  // namespace genzi::lift
