// The reference's schedule (spec §6.3, §6.4, §6.6) from the default config: weight ramps step by step against
// values worked out by hand from the Sketchfab tables, learning rates, and the validation errors.
#include "genzi/lift/schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "genzi/core/config.h"
#include "genzi/core/error.h"

namespace genzi::lift {
namespace {

// The error `f` throws; fails the test when it throws none.
Error error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no genzi::Error thrown";
  return Error("none");
}

TEST(Schedule, SubStagesOfTheReference) {
  const Schedule s = schedule_from_config(Config::defaults(), 0);
  EXPECT_EQ(s.total_steps(), 1600);
  EXPECT_EQ(s.substage(0), 0);
  EXPECT_EQ(s.substage(399), 0);
  EXPECT_EQ(s.substage(400), 1);
  EXPECT_EQ(s.substage(1199), 2);
  EXPECT_EQ(s.substage(1200), 3);
  EXPECT_EQ(s.substage(1599), 3);
  EXPECT_EQ(error_of([&] { s.substage(1600); }).context().field, "step");
  EXPECT_EQ(error_of([&] { s.substage(-1); }).context().field, "step");
}

TEST(Schedule, SketchfabStage0SceneIntersectRamp) {
  // Knots 1, 0.1, 0.01, 0.1, 1: w = w_k + (w_{k+1} - w_k) j / 400.
  const Schedule s = schedule_from_config(Config::defaults(), 0);
  const struct {
    int64_t step;
    double weight;
  } table[] = {
      {0, 1.0},                       // exactly the first knot
      {1, 1.0 - 0.9 / 400},           // 0.99775
      {399, 1.0 - 0.9 * 399 / 400},   // 0.10225: never reaches 0.1 inside sub-stage 0
      {400, 0.1},                     // the next knot, exactly
      {401, 0.1 - 0.09 / 400},        // 0.099775
      {799, 0.1 - 0.09 * 399 / 400},  // 0.010225
      {800, 0.01},
      {1200, 0.1},
      {1599, 0.1 + 0.9 * 399 / 400},  // 0.99775
  };
  for (const auto& row : table) EXPECT_NEAR(s.weight(Term::scene_intersect, row.step), row.weight, 1e-15) << row.step;
  EXPECT_EQ(s.weight(Term::scene_intersect, 0), 1.0);
  EXPECT_EQ(s.weight(Term::scene_intersect, 400), 0.1);
  EXPECT_EQ(s.weight(Term::scene_intersect, 800), 0.01);
  EXPECT_EQ(s.weight(Term::scene_intersect, 1200), 0.1);
}

TEST(Schedule, PriorsStartAtZeroAndRampIn) {
  const Schedule s = schedule_from_config(Config::defaults(), 0);
  // VPoser 0 | 0 | 0 -> 1e-4 | 1e-4 -> 1e-3: exactly 0 (so skipped) up to and including step 800.
  EXPECT_EQ(s.weight(Term::pose_prior, 0), 0.0);
  EXPECT_EQ(s.weight(Term::pose_prior, 799), 0.0);
  EXPECT_EQ(s.weight(Term::pose_prior, 800), 0.0);
  EXPECT_DOUBLE_EQ(s.weight(Term::pose_prior, 801), 1e-4 / 400);
  EXPECT_NEAR(s.weight(Term::pose_prior, 1199), 1e-4 * 399 / 400, 1e-16);
  EXPECT_EQ(s.weight(Term::pose_prior, 1200), 1e-4);
  EXPECT_NEAR(s.weight(Term::pose_prior, 1599), 1e-4 + 9e-4 * 399 / 400, 1e-15);
  // No-contact 0 | 0 | 0 -> 5 | 5 -> 10; angle 0 | 0 | 0 -> 1 | 1.
  EXPECT_EQ(s.weight(Term::scene_nocontact, 800), 0.0);
  EXPECT_DOUBLE_EQ(s.weight(Term::scene_nocontact, 1000), 2.5);
  EXPECT_DOUBLE_EQ(s.weight(Term::scene_nocontact, 1400), 7.5);
  EXPECT_DOUBLE_EQ(s.weight(Term::angle, 1100), 0.75);
  EXPECT_EQ(s.weight(Term::angle, 1599), 1.0);
  // Constant terms and the disabled ones.
  for (const int64_t step : {0, 400, 1234, 1599}) {
    EXPECT_EQ(s.weight(Term::view_count, step), 1.0);
    EXPECT_EQ(s.weight(Term::joint2d_torso, step), 1.0);
    EXPECT_EQ(s.weight(Term::joint2d_limb, step), 1.0);
    EXPECT_EQ(s.weight(Term::self_intersect, step), 0.0);
    EXPECT_EQ(s.weight(Term::floating, step), 0.0);
    EXPECT_EQ(s.weight(Term::joint3d, step), 0.0);
  }
}

TEST(Schedule, SketchfabStage1SelfIntersectAndSceneIntersect) {
  const Schedule s = schedule_from_config(Config::defaults(), 1);
  // Self-intersection 0 | 0 | 0 -> 1e-6 | 1e-6 -> 1e-5.
  EXPECT_EQ(s.weight(Term::self_intersect, 0), 0.0);
  EXPECT_EQ(s.weight(Term::self_intersect, 799), 0.0);
  EXPECT_EQ(s.weight(Term::self_intersect, 800), 0.0);
  EXPECT_DOUBLE_EQ(s.weight(Term::self_intersect, 801), 2.5e-9);
  EXPECT_NEAR(s.weight(Term::self_intersect, 1199), 9.975e-7, 1e-18);
  EXPECT_EQ(s.weight(Term::self_intersect, 1200), 1e-6);
  EXPECT_NEAR(s.weight(Term::self_intersect, 1599), 9.9775e-6, 1e-17);
  // Scene intersection's last knot is 2 in stage 1 (1 in stage 0).
  EXPECT_NEAR(s.weight(Term::scene_intersect, 1599), 0.1 + 1.9 * 399 / 400, 1e-15);  // 1.99525
  EXPECT_NEAR(s.weight(Term::scene_intersect, 401), 0.1 - 0.09 / 400, 1e-15);
}

TEST(Schedule, LearningRatesArePiecewiseConstant) {
  const Schedule s = schedule_from_config(Config::defaults(), 0);
  for (const ParamGroup group : {ParamGroup::transl, ParamGroup::orient, ParamGroup::pose, ParamGroup::betas}) {
    for (const int64_t step : {0, 399, 400, 1599}) EXPECT_EQ(s.learning_rate(group, step), 0.01);
  }
  // The view logits are frozen in sub-stage 0.
  EXPECT_EQ(s.learning_rate(ParamGroup::view_logits, 0), 0.0);
  EXPECT_EQ(s.learning_rate(ParamGroup::view_logits, 399), 0.0);
  EXPECT_EQ(s.learning_rate(ParamGroup::view_logits, 400), 0.01);
  EXPECT_EQ(s.learning_rate(ParamGroup::view_logits, 1599), 0.01);
  EXPECT_EQ(param_group_name(ParamGroup::view_logits), "view_logits");
}

TEST(Schedule, ConfigErrorsNameTheKey) {
  Config config = Config::defaults();
  config.set("lift.weights.stage1.angle", "[0, 0, 1]");
  const Error knots = error_of([&] { schedule_from_config(config, 1); });
  EXPECT_EQ(knots.context().field, "lift.weights.stage1.angle");
  EXPECT_EQ(knots.context().expected, "5 knots (sub-stages + 1)");
  EXPECT_NO_THROW(schedule_from_config(config, 0));  // stage 0's table is untouched

  config = Config::defaults();
  config.set("lift.lrs.pose", "[0.01, -0.01, 0.01, 0.01]");
  EXPECT_EQ(error_of([&] { schedule_from_config(config, 0); }).context().field, "lift.lrs.pose");

  config = Config::defaults();
  config.set("lift.steps", "[400, 400, 400]");  // three sub-stages: every table is now one entry too long
  const Error lengths = error_of([&] { schedule_from_config(config, 0); });
  EXPECT_EQ(lengths.context().field, "lift.lrs.transl");
  EXPECT_EQ(lengths.context().expected, "3 learning rates (one per sub-stage)");

  config = Config::defaults();
  config.set("lift.steps", "[400, 0, 400, 400]");
  EXPECT_EQ(error_of([&] { schedule_from_config(config, 0); }).context().field, "lift.steps");
  config.set("lift.steps", "[400, 400.5, 400, 400]");
  EXPECT_EQ(error_of([&] { schedule_from_config(config, 0); }).context().field, "lift.steps");

  const Error stage = error_of([] { schedule_from_config(Config::defaults(), 2); });
  EXPECT_EQ(stage.context().field, "stage");
  EXPECT_EQ(error_of([] { schedule_from_config(Config::defaults(), -1); }).context().field, "stage");
}

TEST(Schedule, ValidateNamesTheMember) {
  Schedule s = schedule_from_config(Config::defaults(), 0);
  EXPECT_NO_THROW(s.validate("test"));
  s.weight_knots[std::size_t(Term::betas)].push_back(1.0);
  const Error knots = error_of([&] { s.validate("test"); });
  EXPECT_EQ(knots.context().file, "test");
  EXPECT_EQ(knots.context().field, "weight_knots.betas");
  EXPECT_EQ(knots.context().expected, "5 knots (sub-stages + 1)");
  EXPECT_EQ(error_of([&] { s.weight(Term::betas, 0); }).context().field, "weight_knots.betas");

  s = schedule_from_config(Config::defaults(), 0);
  s.weight_knots[std::size_t(Term::angle)][2] = std::nan("");
  EXPECT_EQ(error_of([&] { s.validate("test"); }).context().field, "weight_knots.angle");
  s = schedule_from_config(Config::defaults(), 0);
  s.learning_rates[std::size_t(ParamGroup::orient)][0] = -1e-3;
  EXPECT_EQ(error_of([&] { s.validate("test"); }).context().field, "learning_rates.orient");
  s = schedule_from_config(Config::defaults(), 0);
  s.substage_steps[3] = 0;
  EXPECT_EQ(error_of([&] { s.validate("test"); }).context().field, "substage_steps");
  s.substage_steps.clear();
  EXPECT_EQ(error_of([&] { s.validate("test"); }).context().field, "substage_steps");
}

}  // namespace
}  // namespace genzi::lift
