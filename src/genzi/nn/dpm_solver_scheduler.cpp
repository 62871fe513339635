#include "genzi/nn/dpm_solver_scheduler.h"

#include <algorithm>
#include <cmath>

#include "genzi/core/error.h"
#include "genzi/nn/timestep_spacing.h"

namespace genzi::nn {
namespace {

// The timestep whose log-sigma lies at `sigma`, interpolated linearly, with numpy 1.24's dtypes: the float64
// log is taken down to float32 against the float32 table, and the final blend of indices is float64.
double sigma_to_t(double sigma, const std::vector<float>& log_sigmas) {
  const float log_sigma = static_cast<float>(std::log(sigma));
  const std::int64_t count = static_cast<std::int64_t>(log_sigmas.size());
  std::int64_t low_index = 0;  // argmax of the cumulative count of dists >= 0: the last such index, or 0
  for (std::int64_t i = 0; i < count; ++i) {
    if (log_sigma - log_sigmas[static_cast<std::size_t>(i)] >= 0.0f) low_index = i;
  }
  low_index = std::min(low_index, count - 2);
  const std::int64_t high_index = low_index + 1;
  const float low = log_sigmas[static_cast<std::size_t>(low_index)];
  const float high = log_sigmas[static_cast<std::size_t>(high_index)];
  const float w = std::clamp((low - log_sigma) / (low - high), 0.0f, 1.0f);
  return static_cast<double>(1.0f - w) * static_cast<double>(low_index) +
         static_cast<double>(w) * static_cast<double>(high_index);
}

}  // namespace

std::vector<std::int64_t> karras_timesteps(const at::Tensor& alphas_cumprod, int num_inference_steps) {
  const at::Tensor sigmas_tensor = ((1 - alphas_cumprod) / alphas_cumprod).pow(0.5).contiguous();
  const float* data = sigmas_tensor.data_ptr<float>();
  const std::vector<float> sigmas(data, data + sigmas_tensor.numel());
  std::vector<float> log_sigmas;
  for (const float sigma : sigmas) log_sigmas.push_back(std::log(sigma));
  // diffusers calls the last table entry sigma_min and the first sigma_max; the ramp runs from the table's first
  // (smallest) sigma to its last, and the timesteps are flipped afterwards.
  const double sigma_min = sigmas.back();
  const double sigma_max = sigmas.front();
  const double rho = 7.0;
  const double min_inv_rho = std::pow(sigma_min, 1 / rho);
  const double max_inv_rho = std::pow(sigma_max, 1 / rho);
  std::vector<double> timesteps;
  for (const double ramp : numpy_linspace(0.0, 1.0, num_inference_steps)) {
    const double sigma = std::pow(max_inv_rho + ramp * (min_inv_rho - max_inv_rho), rho);
    timesteps.push_back(sigma_to_t(sigma, log_sigmas));
  }
  std::vector<std::int64_t> rounded = round_to_int64(timesteps);
  std::reverse(rounded.begin(), rounded.end());
  return rounded;
}

DpmSolverMultistepScheduler::DpmSolverMultistepScheduler(SchedulerConfig config) : Scheduler(std::move(config)) {
  require(config_.kind == SchedulerKind::dpm_solver_multistep, "not a DPMSolverMultistepScheduler config",
          {.file = config_.source, .field = "kind", .value = scheduler_kind_name(config_.kind)});
  alpha_t_ = at::sqrt(schedule_.alphas_cumprod);
  sigma_t_ = at::sqrt(1 - schedule_.alphas_cumprod);
  lambda_t_ = at::log(alpha_t_) - at::log(sigma_t_);
  model_outputs_.assign(static_cast<std::size_t>(config_.solver_order), at::Tensor());
}

void DpmSolverMultistepScheduler::set_timesteps(int num_inference_steps) {
  require_inference_steps(num_inference_steps, config_.num_train_timesteps);
  const int steps = num_inference_steps;
  // Timesteps whose lambda is below lambda_min_clipped are cut off the top (matters for cosine schedules).
  const std::int64_t clipped = at::searchsorted(at::flip(lambda_t_, {0}), at::Scalar(config_.lambda_min_clipped)).item<std::int64_t>();
  const std::int64_t last_timestep = config_.num_train_timesteps - clipped;

  std::vector<std::int64_t> timesteps;
  if (config_.timestep_spacing == TimestepSpacing::linspace) {
    timesteps = round_to_int64(numpy_linspace(0.0, static_cast<double>(last_timestep - 1), steps + 1));
    std::reverse(timesteps.begin(), timesteps.end());
    timesteps.pop_back();
  } else if (config_.timestep_spacing == TimestepSpacing::leading) {
    const std::int64_t ratio = last_timestep / (steps + 1);
    for (std::int64_t i = steps; i >= 1; --i) timesteps.push_back(i * ratio + config_.steps_offset);
  } else {
    const double ratio = static_cast<double>(config_.num_train_timesteps) / steps;
    timesteps = round_to_int64(numpy_arange(static_cast<double>(last_timestep), 0.0, -ratio));
    for (auto& timestep : timesteps) timestep -= 1;
  }
  if (config_.use_karras_sigmas) timesteps = karras_timesteps(schedule_.alphas_cumprod, steps);
  // With as many steps as training steps the spacings can repeat a timestep.
  timesteps_ = unique_in_order(timesteps);
  for (const std::int64_t timestep : timesteps_) require_train_timestep(timestep);

  model_outputs_.assign(static_cast<std::size_t>(config_.solver_order), at::Tensor());
  lower_order_nums_ = 0;
}

std::int64_t DpmSolverMultistepScheduler::timestep_at(std::int64_t index) const {
  const std::int64_t count = static_cast<std::int64_t>(timesteps_.size());
  return timesteps_[static_cast<std::size_t>(index < 0 ? index + count : index)];
}

at::Tensor DpmSolverMultistepScheduler::convert_model_output(const at::Tensor& model_output_in, std::int64_t timestep,
                                                             const at::Tensor& sample) const {
  at::Tensor model_output = model_output_in;
  const bool learned = config_.variance_type != VarianceType::none;
  const at::Tensor alpha_t = alpha_t_[timestep];
  const at::Tensor sigma_t = sigma_t_[timestep];
  if (config_.algorithm_type == DpmAlgorithm::dpmsolver_plus_plus) {
    switch (config_.prediction_type) {
      case PredictionType::epsilon:
        if (learned) model_output = model_output.slice(1, 0, 3);
        return (sample - sigma_t * model_output) / alpha_t;
      case PredictionType::sample:
        return model_output;
      case PredictionType::v_prediction:
        return alpha_t * sample - sigma_t * model_output;
    }
  } else {
    switch (config_.prediction_type) {
      case PredictionType::epsilon:
        return learned ? model_output.slice(1, 0, 3) : model_output;
      case PredictionType::sample:
        return (sample - alpha_t * model_output) / sigma_t;
      case PredictionType::v_prediction:
        return alpha_t * model_output + sigma_t * sample;
    }
  }
  throw Error("unknown prediction type", {.file = config_.source, .field = "prediction_type"});
}

at::Tensor DpmSolverMultistepScheduler::first_order_update(const at::Tensor& model_output, std::int64_t timestep,
                                                           std::int64_t prev_timestep, const at::Tensor& sample) const {
  const at::Tensor lambda_t = lambda_t_[prev_timestep], lambda_s = lambda_t_[timestep];
  const at::Tensor alpha_t = alpha_t_[prev_timestep], alpha_s = alpha_t_[timestep];
  const at::Tensor sigma_t = sigma_t_[prev_timestep], sigma_s = sigma_t_[timestep];
  const at::Tensor h = lambda_t - lambda_s;
  if (config_.algorithm_type == DpmAlgorithm::dpmsolver_plus_plus) {
    return (sigma_t / sigma_s) * sample - (alpha_t * (at::exp(-h) - 1.0)) * model_output;
  }
  return (alpha_t / alpha_s) * sample - (sigma_t * (at::exp(h) - 1.0)) * model_output;
}

at::Tensor DpmSolverMultistepScheduler::second_order_update(std::int64_t s1, std::int64_t s0, std::int64_t t,
                                                            const at::Tensor& sample) const {
  const at::Tensor& m0 = model_outputs_[model_outputs_.size() - 1];
  const at::Tensor& m1 = model_outputs_[model_outputs_.size() - 2];
  const at::Tensor lambda_t = lambda_t_[t], lambda_s0 = lambda_t_[s0], lambda_s1 = lambda_t_[s1];
  const at::Tensor alpha_t = alpha_t_[t], alpha_s0 = alpha_t_[s0];
  const at::Tensor sigma_t = sigma_t_[t], sigma_s0 = sigma_t_[s0];
  const at::Tensor h = lambda_t - lambda_s0;
  const at::Tensor h_0 = lambda_s0 - lambda_s1;
  const at::Tensor r0 = h_0 / h;
  const at::Tensor& d0 = m0;
  // Python's 1.0 / r0 is r0.reciprocal() * 1.0.
  const at::Tensor d1 = (r0.reciprocal() * 1.0) * (m0 - m1);
  const bool midpoint = config_.solver_type == DpmSolverType::midpoint;
  if (config_.algorithm_type == DpmAlgorithm::dpmsolver_plus_plus) {
    if (midpoint) {
      return (sigma_t / sigma_s0) * sample - (alpha_t * (at::exp(-h) - 1.0)) * d0 -
             0.5 * (alpha_t * (at::exp(-h) - 1.0)) * d1;
    }
    return (sigma_t / sigma_s0) * sample - (alpha_t * (at::exp(-h) - 1.0)) * d0 +
           (alpha_t * ((at::exp(-h) - 1.0) / h + 1.0)) * d1;
  }
  if (midpoint) {
    return (alpha_t / alpha_s0) * sample - (sigma_t * (at::exp(h) - 1.0)) * d0 -
           0.5 * (sigma_t * (at::exp(h) - 1.0)) * d1;
  }
  return (alpha_t / alpha_s0) * sample - (sigma_t * (at::exp(h) - 1.0)) * d0 -
         (sigma_t * ((at::exp(h) - 1.0) / h - 1.0)) * d1;
}

at::Tensor DpmSolverMultistepScheduler::third_order_update(std::int64_t s2, std::int64_t s1, std::int64_t s0,
                                                           std::int64_t t, const at::Tensor& sample) const {
  const std::size_t last = model_outputs_.size() - 1;
  const at::Tensor& m0 = model_outputs_[last];
  const at::Tensor& m1 = model_outputs_[last - 1];
  const at::Tensor& m2 = model_outputs_[last - 2];
  const at::Tensor lambda_t = lambda_t_[t], lambda_s0 = lambda_t_[s0], lambda_s1 = lambda_t_[s1],
                   lambda_s2 = lambda_t_[s2];
  const at::Tensor alpha_t = alpha_t_[t], alpha_s0 = alpha_t_[s0];
  const at::Tensor sigma_t = sigma_t_[t], sigma_s0 = sigma_t_[s0];
  const at::Tensor h = lambda_t - lambda_s0, h_0 = lambda_s0 - lambda_s1, h_1 = lambda_s1 - lambda_s2;
  const at::Tensor r0 = h_0 / h, r1 = h_1 / h;
  const at::Tensor& d0 = m0;
  const at::Tensor d1_0 = (r0.reciprocal() * 1.0) * (m0 - m1);
  const at::Tensor d1_1 = (r1.reciprocal() * 1.0) * (m1 - m2);
  const at::Tensor d1 = d1_0 + (r0 / (r0 + r1)) * (d1_0 - d1_1);
  const at::Tensor d2 = ((r0 + r1).reciprocal() * 1.0) * (d1_0 - d1_1);
  if (config_.algorithm_type == DpmAlgorithm::dpmsolver_plus_plus) {
    return (sigma_t / sigma_s0) * sample - (alpha_t * (at::exp(-h) - 1.0)) * d0 +
           (alpha_t * ((at::exp(-h) - 1.0) / h + 1.0)) * d1 -
           (alpha_t * ((at::exp(-h) - 1.0 + h) / h.pow(2) - 0.5)) * d2;
  }
  return (alpha_t / alpha_s0) * sample - (sigma_t * (at::exp(h) - 1.0)) * d0 -
         (sigma_t * ((at::exp(h) - 1.0) / h - 1.0)) * d1 - (sigma_t * ((at::exp(h) - 1.0 - h) / h.pow(2) - 0.5)) * d2;
}

at::Tensor DpmSolverMultistepScheduler::step(const at::Tensor& model_output, std::int64_t timestep,
                                             const at::Tensor& sample) {
  require_timesteps_set();
  require_train_timestep(timestep);
  const std::int64_t count = static_cast<std::int64_t>(timesteps_.size());
  // A timestep not in the schedule counts as the last step, as in diffusers.
  const auto found = std::find(timesteps_.begin(), timesteps_.end(), timestep);
  const std::int64_t step_index = found == timesteps_.end() ? count - 1 : found - timesteps_.begin();
  const std::int64_t prev_timestep = step_index == count - 1 ? 0 : timesteps_[static_cast<std::size_t>(step_index + 1)];
  const bool few_steps = config_.lower_order_final && count < 15;
  const bool lower_order_final = step_index == count - 1 && few_steps;
  const bool lower_order_second = step_index == count - 2 && few_steps;

  const at::Tensor converted = convert_model_output(model_output, timestep, sample);
  std::rotate(model_outputs_.begin(), model_outputs_.begin() + 1, model_outputs_.end());
  model_outputs_.back() = converted;

  at::Tensor prev_sample;
  if (config_.solver_order == 1 || lower_order_nums_ < 1 || lower_order_final) {
    prev_sample = first_order_update(converted, timestep, prev_timestep, sample);
  } else if (config_.solver_order == 2 || lower_order_nums_ < 2 || lower_order_second) {
    prev_sample = second_order_update(timestep_at(step_index - 1), timestep, prev_timestep, sample);
  } else {
    prev_sample = third_order_update(timestep_at(step_index - 2), timestep_at(step_index - 1), timestep, prev_timestep,
                                     sample);
  }
  if (lower_order_nums_ < config_.solver_order) ++lower_order_nums_;
  return prev_sample;
}

}  // namespace genzi::nn
