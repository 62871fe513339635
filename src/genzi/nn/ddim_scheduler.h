#pragma once
// DDIMScheduler of diffusers 0.21.4: deterministic for eta = 0; eta > 0 takes the variance noise from the caller.
#include <ATen/ATen.h>

#include <cstdint>

#include "genzi/nn/scheduler.h"

namespace genzi::nn {

class DdimScheduler : public Scheduler {
 public:
  explicit DdimScheduler(SchedulerConfig config);

  void set_timesteps(int num_inference_steps) override;
  at::Tensor step(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample) override;
  // The full DDIM step: eta weighs the added noise (variance_noise must be given when eta > 0);
  // use_clipped_model_output re-derives epsilon from the clipped x0.
  at::Tensor step(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample, double eta,
                  const at::Tensor& variance_noise, bool use_clipped_model_output = false);

 private:
  at::Tensor final_alpha_cumprod_;
  int num_inference_steps_ = 0;
};

}  // namespace genzi::nn
