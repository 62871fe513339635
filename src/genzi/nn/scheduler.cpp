#include "genzi/nn/scheduler.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"
#include "genzi/nn/ddim_scheduler.h"
#include "genzi/nn/dpm_solver_scheduler.h"

namespace genzi::nn {
namespace {

// diffusers' betas_for_alpha_bar with the cosine transform: Python float arithmetic, then float32.
at::Tensor cosine_betas(int count) {
  const auto alpha_bar = [](double t) { return std::pow(std::cos((t + 0.008) / 1.008 * M_PI / 2), 2); };
  std::vector<double> betas;
  for (int i = 0; i < count; ++i) {
    const double t1 = static_cast<double>(i) / count;
    const double t2 = static_cast<double>(i + 1) / count;
    betas.push_back(std::min(1 - alpha_bar(t2) / alpha_bar(t1), 0.999));
  }
  return at::tensor(betas, at::kDouble).to(at::kFloat);
}

// diffusers' rescale_zero_terminal_snr (DDIM): shift and scale sqrt(alphas_cumprod) so the last one is 0.
at::Tensor rescale_zero_terminal_snr(const at::Tensor& betas) {
  const at::Tensor alphas = 1.0 - betas;
  const at::Tensor alphas_cumprod = at::cumprod(alphas, 0);
  at::Tensor alphas_bar_sqrt = alphas_cumprod.sqrt();
  const at::Tensor first = alphas_bar_sqrt[0].clone();
  const at::Tensor last = alphas_bar_sqrt[-1].clone();
  alphas_bar_sqrt -= last;
  alphas_bar_sqrt *= first / (first - last);
  const at::Tensor alphas_bar = alphas_bar_sqrt.pow(2);
  const std::int64_t n = alphas_bar.size(0);
  const at::Tensor ratios = alphas_bar.slice(0, 1, n) / alphas_bar.slice(0, 0, n - 1);
  return 1 - at::cat({alphas_bar.slice(0, 0, 1), ratios});
}

}  // namespace

NoiseSchedule make_noise_schedule(const SchedulerConfig& config) {
  const int count = config.num_train_timesteps;
  at::Tensor betas;
  if (!config.trained_betas.empty()) {
    betas = at::tensor(config.trained_betas, at::kDouble).to(at::kFloat);
  } else if (config.beta_schedule == BetaSchedule::linear) {
    betas = at::linspace(config.beta_start, config.beta_end, count, at::kFloat);
  } else if (config.beta_schedule == BetaSchedule::scaled_linear) {
    // Python's beta ** 0.5 is C pow, not sqrt.
    betas = at::linspace(std::pow(config.beta_start, 0.5), std::pow(config.beta_end, 0.5), count, at::kFloat).pow(2);
  } else {
    betas = cosine_betas(count);
  }
  if (config.kind == SchedulerKind::ddim && config.rescale_betas_zero_snr) betas = rescale_zero_terminal_snr(betas);
  NoiseSchedule schedule;
  schedule.betas = betas;
  schedule.alphas = 1.0 - betas;
  schedule.alphas_cumprod = at::cumprod(schedule.alphas, 0);
  return schedule;
}

Scheduler::Scheduler(SchedulerConfig config) : config_(std::move(config)), schedule_(make_noise_schedule(config_)) {}

at::Tensor Scheduler::timesteps_tensor() const {
  return at::tensor(timesteps_, at::kLong);
}

at::Tensor Scheduler::add_noise(const at::Tensor& original, const at::Tensor& noise, const at::Tensor& timesteps) const {
  require(original.sizes() == noise.sizes(), "add_noise: the noise has another shape than the sample",
          {.field = "noise", .value = shape_text(noise), .expected = shape_text(original)});
  const at::Tensor steps = timesteps.to(original.device());
  require(steps.numel() == 0 || (steps.min().item<std::int64_t>() >= 0 &&
                                 steps.max().item<std::int64_t>() < config_.num_train_timesteps),
          "add_noise: timestep outside the training range",
          {.field = "timesteps", .expected = fmt::format("0 to {}", config_.num_train_timesteps - 1)});
  const at::Tensor alphas_cumprod = schedule_.alphas_cumprod.to(original.device(), original.scalar_type());
  at::Tensor sqrt_alpha_prod = alphas_cumprod.index({steps}).pow(0.5).flatten();
  while (sqrt_alpha_prod.dim() < original.dim()) sqrt_alpha_prod = sqrt_alpha_prod.unsqueeze(-1);
  at::Tensor sqrt_one_minus_alpha_prod = (1 - alphas_cumprod.index({steps})).pow(0.5).flatten();
  while (sqrt_one_minus_alpha_prod.dim() < original.dim()) sqrt_one_minus_alpha_prod = sqrt_one_minus_alpha_prod.unsqueeze(-1);
  return sqrt_alpha_prod * original + sqrt_one_minus_alpha_prod * noise;
}

void Scheduler::require_timesteps_set() const {
  require(!timesteps_.empty(), "the scheduler has no timesteps: call set_timesteps before step",
          {.field = "num_inference_steps"});
}

void Scheduler::require_train_timestep(std::int64_t timestep) const {
  require(timestep >= 0 && timestep < config_.num_train_timesteps, "timestep outside the training range",
          {.field = "timestep", .value = std::to_string(timestep),
           .expected = fmt::format("0 to {}", config_.num_train_timesteps - 1)});
}

std::unique_ptr<Scheduler> make_scheduler(const SchedulerConfig& config) {
  if (config.kind == SchedulerKind::ddim) return std::make_unique<DdimScheduler>(config);
  return std::make_unique<DpmSolverMultistepScheduler>(config);
}

std::unique_ptr<Scheduler> load_scheduler(const std::filesystem::path& config_file, const std::string& kind) {
  return make_scheduler(read_scheduler_config(config_file, scheduler_kind_from_name(kind)));
}

}  // namespace genzi::nn
