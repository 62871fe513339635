#pragma once
// The denoising schedulers the inpainting pipeline can pick by name, at parity with diffusers 0.21.4:
// DPMSolverMultistepScheduler (dpm_solver_scheduler.h) and DDIMScheduler (ddim_scheduler.h).
// Tables and coefficients are float32 CPU tensors computed with the same torch operations diffusers runs, and
// each update is the same tensor expression, so results match diffusers' on the same torch build to the ulp
// (fp16 samples stay fp16, as in diffusers, because 0-d coefficient tensors do not promote them).
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "genzi/nn/scheduler_config.h"

namespace genzi::nn {

// betas (float32 torch, as diffusers' __init__ builds them), alphas = 1 - betas and their cumulative product.
struct NoiseSchedule {
  at::Tensor betas;
  at::Tensor alphas;
  at::Tensor alphas_cumprod;
};
NoiseSchedule make_noise_schedule(const SchedulerConfig& config);

class Scheduler {
 public:
  explicit Scheduler(SchedulerConfig config);
  virtual ~Scheduler() = default;
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  const SchedulerConfig& config() const { return config_; }
  const NoiseSchedule& schedule() const { return schedule_; }

  // Chooses the timesteps for `num_inference_steps` (1..num_train_timesteps) and resets the step state.
  virtual void set_timesteps(int num_inference_steps) = 0;
  // Descending integer timesteps; empty before set_timesteps.
  const std::vector<std::int64_t>& timesteps() const { return timesteps_; }
  at::Tensor timesteps_tensor() const;  // the same as an int64 CPU tensor

  // The sample one step on from `sample` at `timestep` (one of timesteps(), in order) given the model's output.
  virtual at::Tensor step(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample) = 0;

  // sqrt(alphas_cumprod[t]) * original + sqrt(1 - alphas_cumprod[t]) * noise, t broadcast over the batch
  // (diffusers' add_noise, for img2img / strength < 1 starts).
  at::Tensor add_noise(const at::Tensor& original, const at::Tensor& noise, const at::Tensor& timesteps) const;

  double init_noise_sigma() const { return 1.0; }
  // Both schedulers feed the sample to the model unscaled.
  at::Tensor scale_model_input(const at::Tensor& sample, std::int64_t /*timestep*/) const { return sample; }
  // Model calls per timestep (diffusers' class attribute `order`); the pipeline's strength cut uses it.
  int order() const { return 1; }

 protected:
  void require_timesteps_set() const;
  void require_train_timestep(std::int64_t timestep) const;

  SchedulerConfig config_;
  NoiseSchedule schedule_;
  std::vector<std::int64_t> timesteps_;
};

// The scheduler config.kind names.
std::unique_ptr<Scheduler> make_scheduler(const SchedulerConfig& config);
// read_scheduler_config(config_file, scheduler_kind_from_name(kind)) then make_scheduler: what
// `Kind.from_config(pipe.scheduler.config)` gives in diffusers.
std::unique_ptr<Scheduler> load_scheduler(const std::filesystem::path& config_file, const std::string& kind);

}  // namespace genzi::nn
