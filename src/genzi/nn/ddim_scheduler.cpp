#include "genzi/nn/ddim_scheduler.h"

#include <algorithm>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"
#include "genzi/nn/timestep_spacing.h"

namespace genzi::nn {

DdimScheduler::DdimScheduler(SchedulerConfig config) : Scheduler(std::move(config)) {
  require(config_.kind == SchedulerKind::ddim, "not a DDIMScheduler config",
          {.file = config_.source, .field = "kind", .value = scheduler_kind_name(config_.kind)});
  // The last step has no previous alpha product: 1, or (SD's choice) the one of timestep 0.
  final_alpha_cumprod_ = config_.set_alpha_to_one ? at::scalar_tensor(1.0, at::kFloat) : schedule_.alphas_cumprod[0];
}

void DdimScheduler::set_timesteps(int num_inference_steps) {
  require_inference_steps(num_inference_steps, config_.num_train_timesteps);
  const int steps = num_inference_steps;
  const int train = config_.num_train_timesteps;
  std::vector<std::int64_t> timesteps;
  if (config_.timestep_spacing == TimestepSpacing::linspace) {
    timesteps = round_to_int64(numpy_linspace(0.0, static_cast<double>(train - 1), steps));
    std::reverse(timesteps.begin(), timesteps.end());
  } else if (config_.timestep_spacing == TimestepSpacing::leading) {
    const std::int64_t ratio = train / steps;
    for (std::int64_t i = steps - 1; i >= 0; --i) timesteps.push_back(i * ratio + config_.steps_offset);
  } else {
    const double ratio = static_cast<double>(train) / steps;
    timesteps = round_to_int64(numpy_arange(static_cast<double>(train), 0.0, -ratio));
    for (auto& timestep : timesteps) timestep -= 1;
  }
  for (const std::int64_t timestep : timesteps) require_train_timestep(timestep);
  timesteps_ = std::move(timesteps);
  num_inference_steps_ = steps;
}

at::Tensor DdimScheduler::step(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample) {
  return step(model_output, timestep, sample, 0.0, at::Tensor());
}

at::Tensor DdimScheduler::step(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample,
                               double eta, const at::Tensor& variance_noise, bool use_clipped_model_output) {
  require_timesteps_set();
  require_train_timestep(timestep);
  require(eta >= 0.0, "DDIM eta must not be negative", {.field = "eta", .value = std::to_string(eta)});
  // DDIM steps back by the training-to-inference ratio whatever the spacing, as diffusers does.
  const std::int64_t prev_timestep = timestep - config_.num_train_timesteps / num_inference_steps_;

  const at::Tensor alpha_prod_t = schedule_.alphas_cumprod[timestep];
  const at::Tensor alpha_prod_t_prev = prev_timestep >= 0 ? schedule_.alphas_cumprod[prev_timestep] : final_alpha_cumprod_;
  const at::Tensor beta_prod_t = 1 - alpha_prod_t;

  at::Tensor pred_original_sample;
  at::Tensor pred_epsilon;
  switch (config_.prediction_type) {
    case PredictionType::epsilon:
      pred_original_sample = (sample - beta_prod_t.pow(0.5) * model_output) / alpha_prod_t.pow(0.5);
      pred_epsilon = model_output;
      break;
    case PredictionType::sample:
      pred_original_sample = model_output;
      pred_epsilon = (sample - alpha_prod_t.pow(0.5) * pred_original_sample) / beta_prod_t.pow(0.5);
      break;
    case PredictionType::v_prediction:
      pred_original_sample = alpha_prod_t.pow(0.5) * sample - beta_prod_t.pow(0.5) * model_output;
      pred_epsilon = alpha_prod_t.pow(0.5) * model_output + beta_prod_t.pow(0.5) * sample;
      break;
  }
  if (config_.clip_sample) {
    pred_original_sample = pred_original_sample.clamp(-config_.clip_sample_range, config_.clip_sample_range);
  }

  // sigma_t(eta) of DDIM's formula (16).
  const at::Tensor beta_prod_t_prev = 1 - alpha_prod_t_prev;
  const at::Tensor variance = (beta_prod_t_prev / beta_prod_t) * (1 - alpha_prod_t / alpha_prod_t_prev);
  const at::Tensor std_dev_t = eta * variance.pow(0.5);
  if (use_clipped_model_output) {
    pred_epsilon = (sample - alpha_prod_t.pow(0.5) * pred_original_sample) / beta_prod_t.pow(0.5);
  }
  const at::Tensor pred_sample_direction = (1 - alpha_prod_t_prev - std_dev_t.pow(2)).pow(0.5) * pred_epsilon;
  at::Tensor prev_sample = alpha_prod_t_prev.pow(0.5) * pred_original_sample + pred_sample_direction;
  if (eta > 0.0) {
    require(variance_noise.defined(), "DDIM with eta > 0 needs the variance noise", {.field = "variance_noise"});
    require(variance_noise.sizes() == model_output.sizes(), "DDIM variance noise has the wrong shape",
            {.field = "variance_noise", .value = shape_text(variance_noise), .expected = shape_text(model_output)});
    prev_sample = prev_sample + std_dev_t * variance_noise;
  }
  return prev_sample;
}

}  // namespace genzi::nn
