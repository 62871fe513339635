// Schedulers: parity with diffusers 0.21.4 (tests/oracle/scheduler_oracle.py) on timesteps, every step's
// prev_sample and add_noise; config reading as Target.from_config(pipe.scheduler.config); error cases.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "genzi/core/atomic_file.h"
#include "genzi/core/tensor_io.h"
#include "genzi/nn/ddim_scheduler.h"
#include "genzi/nn/json_config.h"
#include "genzi/nn/dpm_solver_scheduler.h"
#include "genzi/nn/scheduler.h"
#include "genzi/nn/scheduler_config.h"
#include "genzi/nn/timestep_spacing.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {

// The SD2 scheduler config (docs model-facts §1.6).
nlohmann::json sd_config() {
  return {{"_class_name", "PNDMScheduler"}, {"_diffusers_version", "0.8.0"}, {"beta_end", 0.012},
          {"beta_schedule", "scaled_linear"}, {"beta_start", 0.00085}, {"clip_sample", false},
          {"num_train_timesteps", 1000}, {"prediction_type", "epsilon"}, {"set_alpha_to_one", false},
          {"skip_prk_steps", true}, {"steps_offset", 1}, {"trained_betas", nullptr}};
}

std::filesystem::path write_config(const std::string& test, const nlohmann::json& json) {
  const auto dir = test::scratch_dir(test);
  const auto file = dir / "scheduler_config.json";
  write_file_atomically(file, json.dump(2));
  return file;
}

SchedulerConfig sd(SchedulerKind kind, const nlohmann::json& changes = nlohmann::json::object()) {
  nlohmann::json json = sd_config();
  json.update(changes);
  return scheduler_config_from_json(JsonConfig("sd/scheduler/scheduler_config.json", json), kind);
}

double max_abs_diff(const at::Tensor& a, const at::Tensor& b) {
  return (a.to(at::kDouble) - b.to(at::kDouble)).abs().max().item<double>();
}

// ---- the oracle runs --------------------------------------------------------------------------------------------

class SchedulerOracle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(test::scratch_dir("nn_scheduler_oracle"));
    test::run_oracle("scheduler_oracle.py", "--out '" + dir_->string() + "' --seed 7", *dir_);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(*dir_ / "cases.json")) << "the oracle did not finish";
    inputs_ = load_safetensors(*dir_ / "inputs.safetensors");
    cases_ = nlohmann::json::parse(read_file(*dir_ / "cases.json"));
  }
  static std::filesystem::path* dir_;
  std::map<std::string, at::Tensor> inputs_;
  nlohmann::json cases_;
};
std::filesystem::path* SchedulerOracle::dir_ = nullptr;

int config_train_steps(const Scheduler& scheduler) { return scheduler.config().num_train_timesteps; }

// The stepped run the oracle made: the sample stepped with model_outputs[i] at step i.
at::Tensor run_steps(Scheduler& scheduler, int steps, const std::map<std::string, at::Tensor>& inputs, double eta,
                     at::ScalarType dtype) {
  scheduler.set_timesteps(steps);
  at::Tensor x = inputs.at("sample").to(dtype);
  std::vector<at::Tensor> out;
  auto* ddim = dynamic_cast<DdimScheduler*>(&scheduler);
  for (std::size_t i = 0; i < scheduler.timesteps().size(); ++i) {
    const at::Tensor model_output = inputs.at("model_outputs")[static_cast<std::int64_t>(i)].to(dtype);
    const std::int64_t t = scheduler.timesteps()[i];
    if (ddim != nullptr && eta > 0) {
      x = ddim->step(model_output, t, x, eta, inputs.at("noise")[static_cast<std::int64_t>(i)].to(dtype));
    } else {
      x = scheduler.step(model_output, t, x);
    }
    EXPECT_EQ(x.scalar_type(), dtype);
    out.push_back(x);
  }
  return at::stack(out);
}

TEST_F(SchedulerOracle, TimestepsAndStepsMatchDiffusers) {
  // Every case the oracle defines is checked; a shrunken manifest would be a broken oracle.
  ASSERT_GE(cases_.size(), 28u);
  int stepped_runs = 0;
  double worst = 0.0;
  int rejected_runs = 0;
  for (const auto& entry : cases_) {
    const std::string name = entry.at("name").get<std::string>() + "/" + entry.at("kind").get<std::string>();
    SCOPED_TRACE(name);
    try {
    const auto kind = scheduler_kind_from_name(entry.at("kind").get<std::string>());
    const auto scheduler = make_scheduler(read_scheduler_config(entry.at("config").get<std::string>(), kind));
    const auto expected = load_safetensors(*dir_ / (entry.at("name").get<std::string>() + "_" +
                                                    entry.at("kind").get<std::string>() + ".safetensors"));
    const double eta = entry.at("eta").get<double>();
    std::vector<int> all_steps = entry.at("steps").get<std::vector<int>>();
    for (const int n : entry.at("timesteps_only").get<std::vector<int>>()) all_steps.push_back(n);
    for (const int n : all_steps) {
      scheduler->set_timesteps(n);
      const at::Tensor want = expected.at("timesteps_" + std::to_string(n));
      EXPECT_TRUE(at::equal(scheduler->timesteps_tensor(), want))
          << "N=" << n << ": genzi " << scheduler->timesteps_tensor() << "\ndiffusers " << want;
    }
    for (const int n : entry.at("steps").get<std::vector<int>>()) {
      const at::Tensor got = run_steps(*scheduler, n, inputs_, eta, at::kFloat);
      const at::Tensor want = expected.at("prev_" + std::to_string(n));
      ASSERT_EQ(got.sizes(), want.sizes()) << "N=" << n;
      const double diff = max_abs_diff(got, want);
      worst = std::max(worst, diff);
      EXPECT_LE(diff, 1e-5) << "N=" << n;
      ++stepped_runs;
    }
    for (const int n : entry.at("fp16_steps").get<std::vector<int>>()) {
      const at::Tensor got = run_steps(*scheduler, n, inputs_, eta, at::kHalf);
      const at::Tensor want = expected.at("prev_fp16_" + std::to_string(n));
      ASSERT_EQ(got.sizes(), want.sizes()) << "N=" << n;
      // The same torch operations on the same build: fp16 must agree to the bit, like float32 does.
      EXPECT_TRUE(at::equal(got, want)) << "fp16 N=" << n << " differs by " << max_abs_diff(got, want);
    }
    const at::Tensor noisy = scheduler->add_noise(inputs_.at("original"), inputs_.at("add_noise_noise"),
                                                  inputs_.at("add_noise_timesteps"));
    EXPECT_LE(max_abs_diff(noisy, expected.at("add_noise")), 1e-6);
    for (const int n : entry.at("rejected").get<std::vector<int>>()) {
      test::expect_error([&] { scheduler->set_timesteps(n); }, {"timestep", std::to_string(config_train_steps(*scheduler))});
      ++rejected_runs;
    }
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": " << e.what();
    }
  }
  EXPECT_GE(stepped_runs, 60);
  // steps_offset 1 pushes leading spacing to timestep 1000: DDIM at N = 1000, DPM-Solver (N + 1 slots) at N = 999.
  EXPECT_EQ(rejected_runs, 2);
  std::cout << "[scheduler parity] " << stepped_runs << " stepped runs, worst max abs difference " << worst << "\n";
}

// ---- config reading ---------------------------------------------------------------------------------------------

TEST(SchedulerConfig, SdPndmConfigTakenOverByDpmSolver) {
  const auto file = write_config("nn_scheduler_sd_dpm", sd_config());
  const SchedulerConfig config = read_scheduler_config(file, SchedulerKind::dpm_solver_multistep);
  EXPECT_EQ(config.source, file.string());
  EXPECT_EQ(config.num_train_timesteps, 1000);
  EXPECT_DOUBLE_EQ(config.beta_start, 0.00085);
  EXPECT_DOUBLE_EQ(config.beta_end, 0.012);
  EXPECT_EQ(config.beta_schedule, BetaSchedule::scaled_linear);
  EXPECT_EQ(config.steps_offset, 1);
  EXPECT_EQ(config.prediction_type, PredictionType::epsilon);
  // Not in the file: DPMSolverMultistepScheduler's own defaults.
  EXPECT_EQ(config.timestep_spacing, TimestepSpacing::linspace);
  EXPECT_EQ(config.solver_order, 2);
  EXPECT_EQ(config.algorithm_type, DpmAlgorithm::dpmsolver_plus_plus);
  EXPECT_EQ(config.solver_type, DpmSolverType::midpoint);
  EXPECT_TRUE(config.lower_order_final);
  EXPECT_FALSE(config.use_karras_sigmas);
  EXPECT_TRUE(std::isinf(config.lambda_min_clipped) && config.lambda_min_clipped < 0);
}

TEST(SchedulerConfig, SdPndmConfigTakenOverByDdim) {
  const SchedulerConfig config = sd(SchedulerKind::ddim);
  EXPECT_EQ(config.timestep_spacing, TimestepSpacing::leading);  // DDIM's default, the file has none
  EXPECT_FALSE(config.clip_sample);                               // the file's, over DDIM's default true
  EXPECT_FALSE(config.set_alpha_to_one);
  const SchedulerConfig defaults = default_scheduler_config(SchedulerKind::ddim);
  EXPECT_TRUE(defaults.clip_sample);
  EXPECT_TRUE(defaults.set_alpha_to_one);
}

TEST(SchedulerConfig, AbsentPredictionTypeMeansEpsilonAndNullMeansDefault) {
  nlohmann::json json = sd_config();
  json.erase("prediction_type");
  json["timestep_spacing"] = nullptr;
  const auto config = scheduler_config_from_json(JsonConfig("sd15.json", json), SchedulerKind::dpm_solver_multistep);
  EXPECT_EQ(config.prediction_type, PredictionType::epsilon);
  EXPECT_EQ(config.timestep_spacing, TimestepSpacing::linspace);
}

TEST(SchedulerConfig, SchedulerKindNames) {
  EXPECT_EQ(scheduler_kind_from_name("ddim"), SchedulerKind::ddim);
  EXPECT_EQ(scheduler_kind_from_name("DPMSolverMultistepScheduler"), SchedulerKind::dpm_solver_multistep);
  test::expect_error([] { scheduler_kind_from_name("euler"); }, {"unknown scheduler", "euler", "ddim"});
  const auto file = write_config("nn_scheduler_factory", sd_config());
  EXPECT_NE(dynamic_cast<DdimScheduler*>(load_scheduler(file, "ddim").get()), nullptr);
  EXPECT_NE(dynamic_cast<DpmSolverMultistepScheduler*>(load_scheduler(file, "dpm_solver_multistep").get()), nullptr);
}

// ---- values the docs state (model-facts §1.6, §1.9; reference-spec §4.1) ------------------------------------------

TEST(DpmSolverScheduler, SdScheduleMatchesTheDocumentedValues) {
  DpmSolverMultistepScheduler scheduler(sd(SchedulerKind::dpm_solver_multistep));
  const at::Tensor alphas_cumprod = scheduler.schedule().alphas_cumprod;
  EXPECT_NEAR(alphas_cumprod[0].item<double>(), 0.99915, 1e-6);
  EXPECT_NEAR(alphas_cumprod[999].item<double>(), 0.0046601, 1e-6);
  const double sigma_999 = std::sqrt((1 - alphas_cumprod[999].item<double>()) / alphas_cumprod[999].item<double>());
  EXPECT_NEAR(sigma_999, 14.6146, 1e-3);
  scheduler.set_timesteps(25);
  const std::vector<std::int64_t> want25 = {999, 959, 919, 879, 839, 799, 759, 719, 679, 639, 599, 559, 519,
                                            480, 440, 400, 360, 320, 280, 240, 200, 160, 120, 80,  40};
  EXPECT_EQ(scheduler.timesteps(), want25);
  scheduler.set_timesteps(30);
  EXPECT_EQ(scheduler.timesteps()[15], 499);  // 15 * 33.3 = 499.5 rounds to even
  scheduler.set_timesteps(50);
  EXPECT_EQ(scheduler.timesteps().front(), 999);
  EXPECT_EQ(scheduler.timesteps()[25], 500);
  EXPECT_EQ(scheduler.timesteps().back(), 20);
}

TEST(DpmSolverScheduler, FirstStepIsTheDdimLikeFirstOrderUpdate) {
  DpmSolverMultistepScheduler scheduler(sd(SchedulerKind::dpm_solver_multistep));
  scheduler.set_timesteps(10);
  const auto t = scheduler.timesteps()[0];
  const auto s = scheduler.timesteps()[1];
  const at::Tensor x = at::randn({1, 4, 2, 2}, at::kDouble).to(at::kFloat);
  const at::Tensor eps = at::randn({1, 4, 2, 2}, at::kDouble).to(at::kFloat);
  const at::Tensor got = scheduler.step(eps, t, x);
  // x' = (σ_s/σ_t) x − α_s (e^{−h} − 1) x̂0 in double from the same tables.
  const auto value = [](const at::Tensor& table, std::int64_t i) { return table[i].item<double>(); };
  const double alpha_t = value(scheduler.alpha_t(), t), sigma_t = value(scheduler.sigma_t(), t);
  const double alpha_s = value(scheduler.alpha_t(), s), sigma_s = value(scheduler.sigma_t(), s);
  const double h = std::log(alpha_s / sigma_s) - std::log(alpha_t / sigma_t);
  const at::Tensor x0 = (x.to(at::kDouble) - sigma_t * eps.to(at::kDouble)) / alpha_t;
  const at::Tensor want = (sigma_s / sigma_t) * x.to(at::kDouble) - alpha_s * (std::exp(-h) - 1) * x0;
  EXPECT_LE(max_abs_diff(got, want), 1e-4);
}

TEST(TimestepSpacing, NumpyArithmetic) {
  EXPECT_EQ(round_to_int64({0.5, 1.5, 2.5, -0.5, 499.5, 2.4999}), (std::vector<std::int64_t>{0, 2, 2, 0, 500, 2}));
  EXPECT_EQ(numpy_linspace(0, 999, 1), std::vector<double>{0.0});
  EXPECT_EQ(numpy_linspace(0, 999, 2), (std::vector<double>{0.0, 999.0}));
  EXPECT_EQ(numpy_arange(1000, 0, -1000.0 / 3).size(), 3u);
  EXPECT_EQ(unique_in_order({5, 3, 5, 1, 3}), (std::vector<std::int64_t>{5, 3, 1}));
}

// ---- errors -----------------------------------------------------------------------------------------------------

TEST(SchedulerConfig, BadValuesNameFileAndField) {
  nlohmann::json json = sd_config();
  json["beta_schedule"] = "quadratic";
  const auto file = write_config("nn_scheduler_bad_beta", json);
  test::expect_error([&] { read_scheduler_config(file, SchedulerKind::dpm_solver_multistep); },
                     {"beta_schedule", "quadratic", file.string(), "scaled_linear"});
  test::expect_error([] { sd(SchedulerKind::ddim, {{"prediction_type", "x0"}}); }, {"prediction_type", "x0"});
  test::expect_error([] { sd(SchedulerKind::ddim, {{"timestep_spacing", "uniform"}}); }, {"timestep_spacing", "uniform"});
  test::expect_error([] { sd(SchedulerKind::dpm_solver_multistep, {{"thresholding", true}}); },
                     {"not implemented", "thresholding"});
  test::expect_error([] { sd(SchedulerKind::dpm_solver_multistep, {{"algorithm_type", "sde-dpmsolver++"}}); },
                     {"not implemented", "algorithm_type", "sde-dpmsolver++"});
  test::expect_error([] { sd(SchedulerKind::dpm_solver_multistep, {{"solver_type", "euler"}}); }, {"solver_type", "euler"});
  test::expect_error([] { sd(SchedulerKind::dpm_solver_multistep, {{"solver_order", 4}}); }, {"solver_order", "4"});
  test::expect_error([] { sd(SchedulerKind::dpm_solver_multistep, {{"beta_start", "small"}}); },
                     {"beta_start", "wrong type", "sd/scheduler/scheduler_config.json"});
  test::expect_error([] { sd(SchedulerKind::dpm_solver_multistep, {{"beta_end", 1.5}}); }, {"beta_end", "1.5"});
  test::expect_error([] { sd(SchedulerKind::ddim, {{"trained_betas", {0.1, 0.2}}}); }, {"trained_betas", "2 entries"});
  test::expect_error([] { sd(SchedulerKind::ddim, {{"num_train_timesteps", 0}}); }, {"num_train_timesteps"});
  // A DDPM config's variance type is not "learned": the model output has no variance channels.
  EXPECT_EQ(sd(SchedulerKind::dpm_solver_multistep, {{"variance_type", "fixed_small"}}).variance_type, VarianceType::none);
}

TEST(Scheduler, RejectsBadStepCountsAndOutOfOrderUse) {
  for (const auto kind : {SchedulerKind::dpm_solver_multistep, SchedulerKind::ddim}) {
    const auto scheduler = make_scheduler(sd(kind));
    SCOPED_TRACE(scheduler_kind_name(kind));
    const at::Tensor x = at::zeros({1, 4, 2, 2});
    test::expect_error([&] { scheduler->step(x, 999, x); }, {"set_timesteps"});
    test::expect_error([&] { scheduler->set_timesteps(0); }, {"num_inference_steps", "0", "1000"});
    test::expect_error([&] { scheduler->set_timesteps(1001); }, {"num_inference_steps", "1001"});
    scheduler->set_timesteps(10);
    test::expect_error([&] { scheduler->step(x, 1000, x); }, {"timestep", "1000"});
    test::expect_error([&] { scheduler->add_noise(x, at::zeros({1, 4, 2, 3}), at::tensor({5}, at::kLong)); },
                       {"noise"});
  }
  // leading with steps_offset 1 and as many steps as training steps would reach timestep 1000.
  DdimScheduler ddim(sd(SchedulerKind::ddim));
  test::expect_error([&] { ddim.set_timesteps(1000); }, {"timestep", "1000"});
  ddim.set_timesteps(10);
  const at::Tensor x = at::zeros({1, 4, 2, 2});
  test::expect_error([&] { ddim.step(x, ddim.timesteps()[0], x, 0.5, at::Tensor()); }, {"variance noise"});
  test::expect_error([] { DdimScheduler wrong(sd(SchedulerKind::dpm_solver_multistep)); }, {"DDIMScheduler"});
}

}  // namespace
}  // namespace genzi::nn
