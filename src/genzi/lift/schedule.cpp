#include "genzi/lift/schedule.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "genzi/core/error.h"

namespace genzi::lift {

std::string_view param_group_name(ParamGroup group) {
  switch (group) {
    case ParamGroup::transl: return "transl";
    case ParamGroup::orient: return "orient";
    case ParamGroup::pose: return "pose";
    case ParamGroup::betas: return "betas";
    case ParamGroup::view_logits: return "view_logits";
  }
  return "unknown";  // unreachable for valid enumerators; keeps -Wreturn-type quiet
}

namespace {

// How errors name the lists: the struct's members for validate(), the config keys for schedule_from_config.
struct ListKeys {
  std::string steps;
  std::string learning_rate_prefix;
  std::string weight_prefix;
};

struct Position {
  int64_t substage;
  int64_t local_step;
  int64_t length;
};

Position locate(const Schedule& schedule, int64_t step) {
  require(step >= 0 && step < schedule.total_steps(), "step is outside the schedule",
          {.field = "step", .value = std::to_string(step),
           .expected = "a step in [0, " + std::to_string(schedule.total_steps()) + ")"});
  // step < total_steps() stops the walk inside the last sub-stage at the latest.
  int64_t start = 0;
  std::size_t k = 0;
  while (step >= start + schedule.substage_steps[k]) start += schedule.substage_steps[k++];
  return {int64_t(k), step - start, schedule.substage_steps[k]};
}

void check_list(const std::vector<double>& values, std::size_t count, const std::string& count_text,
                const std::string& origin, const std::string& key) {
  require(values.size() == count, "schedule list has the wrong length",
          {.file = origin, .field = key, .value = std::to_string(values.size()) + " values", .expected = count_text});
  for (const double v : values) {
    require(std::isfinite(v) && v >= 0, "schedule value must be finite and non-negative",
            {.file = origin, .field = key, .value = fmt::format("{}", v), .expected = "a finite value >= 0"});
  }
}

void check(const Schedule& schedule, const std::string& origin, const ListKeys& keys) {
  const std::size_t substages = schedule.substage_steps.size();
  require(substages > 0, "schedule has no sub-stage",
          {.file = origin, .field = keys.steps, .value = "[]", .expected = "at least one sub-stage length"});
  for (const int64_t steps : schedule.substage_steps) {
    require(steps >= 1, "sub-stage length must be at least 1",
            {.file = origin, .field = keys.steps, .value = std::to_string(steps), .expected = "a step count >= 1"});
  }
  const std::string n = std::to_string(substages);
  for (const ParamGroup group : kAllParamGroups) {
    check_list(schedule.learning_rates[std::size_t(group)], substages, n + " learning rates (one per sub-stage)",
               origin, keys.learning_rate_prefix + std::string(param_group_name(group)));
  }
  for (const Term term : kAllTerms) {
    check_list(schedule.weight_knots[std::size_t(term)], substages + 1,
               std::to_string(substages + 1) + " knots (sub-stages + 1)", origin,
               keys.weight_prefix + std::string(term_name(term)));
  }
}

}  // namespace

int64_t Schedule::total_steps() const {
  int64_t total = 0;
  for (const int64_t steps : substage_steps) total += steps;
  return total;
}

int64_t Schedule::substage(int64_t step) const { return locate(*this, step).substage; }

double Schedule::weight(Term term, int64_t step) const {
  const Position at = locate(*this, step);
  const std::vector<double>& knots = weight_knots[std::size_t(term)];
  require(knots.size() == substage_steps.size() + 1, "schedule has the wrong number of knots",
          {.field = "weight_knots." + std::string(term_name(term)), .value = std::to_string(knots.size()),
           .expected = std::to_string(substage_steps.size() + 1) + " knots (sub-stages + 1)"});
  const double start = knots[std::size_t(at.substage)], end = knots[std::size_t(at.substage) + 1];
  // The reference's order of operations: w_k + (w_{k+1} - w_k) * j / n.
  return start + (end - start) * double(at.local_step) / double(at.length);
}

double Schedule::learning_rate(ParamGroup group, int64_t step) const {
  const Position at = locate(*this, step);
  const std::vector<double>& rates = learning_rates[std::size_t(group)];
  require(rates.size() == substage_steps.size(), "schedule has the wrong number of learning rates",
          {.field = "learning_rates." + std::string(param_group_name(group)), .value = std::to_string(rates.size()),
           .expected = std::to_string(substage_steps.size()) + " learning rates (one per sub-stage)"});
  return rates[std::size_t(at.substage)];
}

void Schedule::validate(const std::string& origin) const {
  check(*this, origin, {.steps = "substage_steps", .learning_rate_prefix = "learning_rates.", .weight_prefix = "weight_knots."});
}

Schedule schedule_from_config(const Config& config, int stage) {
  require(stage == 0 || stage == 1, "unknown optimisation stage",
          {.field = "stage", .value = std::to_string(stage), .expected = "0 (initial fit) or 1 (refinement)"});
  Schedule schedule;
  for (const double steps : config.numbers("lift.steps")) {
    // Whole numbers only; the range check keeps the conversion defined (check() then requires >= 1).
    require(std::isfinite(steps) && steps == std::floor(steps) && std::abs(steps) < 1e15,
            "sub-stage length must be a whole number of steps",
            {.field = "lift.steps", .value = fmt::format("{}", steps), .expected = "a step count >= 1"});
    schedule.substage_steps.push_back(int64_t(steps));
  }
  for (const ParamGroup group : kAllParamGroups) {
    schedule.learning_rates[std::size_t(group)] = config.numbers("lift.lrs." + std::string(param_group_name(group)));
  }
  const std::string weights = "lift.weights.stage" + std::to_string(stage) + ".";
  for (const Term term : kAllTerms) {
    schedule.weight_knots[std::size_t(term)] = config.numbers(weights + std::string(term_name(term)));
  }
  check(schedule, "", {.steps = "lift.steps", .learning_rate_prefix = "lift.lrs.", .weight_prefix = weights});
  return schedule;
}

}  // namespace genzi::lift
