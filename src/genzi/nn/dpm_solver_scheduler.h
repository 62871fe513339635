#pragma once
// DPMSolverMultistepScheduler of diffusers 0.21.4 (non-SDE): DPM-Solver++ / DPM-Solver of order 1-3 with the
// multistep history, lower_order_final below 15 steps, and the last step going to timestep 0 (alpha_t[0]),
// which is what that version does (later versions step to sigma 0 instead).
#include <ATen/ATen.h>

#include <cstdint>
#include <vector>

#include "genzi/nn/scheduler.h"

namespace genzi::nn {

class DpmSolverMultistepScheduler : public Scheduler {
 public:
  explicit DpmSolverMultistepScheduler(SchedulerConfig config);

  void set_timesteps(int num_inference_steps) override;
  at::Tensor step(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample) override;

  // The VP tables the updates index by timestep: sqrt(alphas_cumprod), sqrt(1 - alphas_cumprod) and their log ratio.
  const at::Tensor& alpha_t() const { return alpha_t_; }
  const at::Tensor& sigma_t() const { return sigma_t_; }
  const at::Tensor& lambda_t() const { return lambda_t_; }

 private:
  // The model output as the solver's variable: x0 for dpmsolver++, epsilon for dpmsolver.
  at::Tensor convert_model_output(const at::Tensor& model_output, std::int64_t timestep, const at::Tensor& sample) const;
  at::Tensor first_order_update(const at::Tensor& model_output, std::int64_t timestep, std::int64_t prev_timestep,
                                const at::Tensor& sample) const;
  at::Tensor second_order_update(std::int64_t s1, std::int64_t s0, std::int64_t prev_timestep, const at::Tensor& sample) const;
  at::Tensor third_order_update(std::int64_t s2, std::int64_t s1, std::int64_t s0, std::int64_t prev_timestep,
                                const at::Tensor& sample) const;
  // timesteps_[index] with Python's negative indexing (diffusers reads timesteps[step_index - 1]).
  std::int64_t timestep_at(std::int64_t index) const;

  at::Tensor alpha_t_;
  at::Tensor sigma_t_;
  at::Tensor lambda_t_;
  std::vector<at::Tensor> model_outputs_;  // solver_order slots, oldest first; undefined until filled
  int lower_order_nums_ = 0;
};

// The Karras et al. timesteps diffusers 0.21.4 derives for use_karras_sigmas (before de-duplication).
std::vector<std::int64_t> karras_timesteps(const at::Tensor& alphas_cumprod, int num_inference_steps);

}  // namespace genzi::nn
