#pragma once
// The settings of a diffusion scheduler, read from a diffusers `scheduler/scheduler_config.json` the way
// diffusers 0.21.4 `Target.from_config(pipe.scheduler.config)` reads it: the fields the file has are taken over
// (whatever class the file names; SD folders ship a PNDMScheduler config) and the target class's defaults fill
// the rest. Fields of other scheduler classes are ignored; values genzi does not implement are errors.
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace genzi::nn {

class JsonConfig;

enum class SchedulerKind { dpm_solver_multistep, ddim };
enum class BetaSchedule { linear, scaled_linear, squaredcos_cap_v2 };
enum class PredictionType { epsilon, v_prediction, sample };
enum class TimestepSpacing { linspace, leading, trailing };
enum class DpmAlgorithm { dpmsolver_plus_plus, dpmsolver };  // "dpmsolver++", "dpmsolver" (SDE variants: not implemented)
enum class DpmSolverType { midpoint, heun };
enum class VarianceType { none, learned, learned_range };      // learned*: the model output carries variance channels

// "dpm_solver_multistep" or "ddim" (also the diffusers class names); anything else is a genzi::Error.
SchedulerKind scheduler_kind_from_name(const std::string& name);
const char* scheduler_kind_name(SchedulerKind kind);  // "dpm_solver_multistep", "ddim"

struct SchedulerConfig {
  SchedulerKind kind = SchedulerKind::dpm_solver_multistep;
  std::string source;  // the file the values came from, for errors; empty for built-in defaults

  // Shared by both classes (their defaults agree except timestep_spacing).
  int num_train_timesteps = 1000;
  double beta_start = 0.0001;
  double beta_end = 0.02;
  BetaSchedule beta_schedule = BetaSchedule::linear;
  std::vector<double> trained_betas;  // non-empty: used instead of beta_schedule (num_train_timesteps entries)
  PredictionType prediction_type = PredictionType::epsilon;
  TimestepSpacing timestep_spacing = TimestepSpacing::linspace;  // DDIM's default is leading
  int steps_offset = 0;

  // DPMSolverMultistepScheduler only.
  int solver_order = 2;
  DpmAlgorithm algorithm_type = DpmAlgorithm::dpmsolver_plus_plus;
  DpmSolverType solver_type = DpmSolverType::midpoint;
  bool lower_order_final = true;
  bool use_karras_sigmas = false;
  double lambda_min_clipped = -std::numeric_limits<double>::infinity();
  VarianceType variance_type = VarianceType::none;

  // DDIMScheduler only.
  bool clip_sample = true;
  double clip_sample_range = 1.0;
  bool set_alpha_to_one = true;
  bool rescale_betas_zero_snr = false;
};

// The target class's defaults (diffusers 0.21.4 __init__ signature).
SchedulerConfig default_scheduler_config(SchedulerKind kind);

// The fields of `json` that `kind` knows, over its defaults. Errors name json.file() and the field.
SchedulerConfig scheduler_config_from_json(const JsonConfig& json, SchedulerKind kind);
// read_json_config(file) then scheduler_config_from_json.
SchedulerConfig read_scheduler_config(const std::filesystem::path& file, SchedulerKind kind);

}  // namespace genzi::nn
