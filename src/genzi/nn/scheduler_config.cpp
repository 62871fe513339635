#include "genzi/nn/scheduler_config.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "genzi/core/error.h"
#include "genzi/nn/json_config.h"

namespace genzi::nn {
namespace {

template <typename Enum>
using Choices = std::vector<std::pair<std::string, Enum>>;

template <typename Enum>
std::string choice_list(const Choices<Enum>& choices) {
  std::string text;
  for (const auto& [name, value] : choices) text += (text.empty() ? "\"" : ", \"") + name + "\"";
  return text;
}

// One of `choices` by name; `unsupported` lists names diffusers knows but genzi does not implement.
template <typename Enum>
Enum read_choice(const JsonConfig& json, const std::string& field, Enum fallback, const Choices<Enum>& choices,
                 const std::vector<std::string>& unsupported = {}) {
  if (!json.has(field)) return fallback;
  const std::string name = json.require<std::string>(field);
  for (const auto& [choice, value] : choices) {
    if (choice == name) return value;
  }
  for (const auto& known : unsupported) {
    if (known == name) {
      throw Error("scheduler setting is not implemented in genzi",
                  {.file = json.file().string(), .field = field, .value = name, .expected = choice_list(choices)});
    }
  }
  throw Error("unknown scheduler setting",
              {.file = json.file().string(), .field = field, .value = name, .expected = choice_list(choices)});
}

void check(bool condition, const JsonConfig& json, const std::string& field, const std::string& value,
           const std::string& expected) {
  require(condition, "scheduler setting out of range",
          {.file = json.file().string(), .field = field, .value = value, .expected = expected});
}

void read_shared_fields(const JsonConfig& json, SchedulerConfig& config) {
  config.num_train_timesteps = json.get<int>("num_train_timesteps", config.num_train_timesteps);
  check(config.num_train_timesteps >= 1, json, "num_train_timesteps", std::to_string(config.num_train_timesteps),
        "at least 1");
  config.beta_start = json.get<double>("beta_start", config.beta_start);
  config.beta_end = json.get<double>("beta_end", config.beta_end);
  for (const auto& [field, beta] : {std::pair{"beta_start", config.beta_start}, std::pair{"beta_end", config.beta_end}}) {
    check(std::isfinite(beta) && beta >= 0.0 && beta < 1.0, json, field, fmt::format("{}", beta), "0 <= beta < 1");
  }
  config.beta_schedule =
      read_choice(json, "beta_schedule", config.beta_schedule,
                  Choices<BetaSchedule>{{"linear", BetaSchedule::linear},
                                        {"scaled_linear", BetaSchedule::scaled_linear},
                                        {"squaredcos_cap_v2", BetaSchedule::squaredcos_cap_v2}});
  config.trained_betas = json.get<std::vector<double>>("trained_betas", {});
  if (!config.trained_betas.empty()) {
    check(config.trained_betas.size() == static_cast<std::size_t>(config.num_train_timesteps), json, "trained_betas",
          fmt::format("{} entries", config.trained_betas.size()),
          fmt::format("num_train_timesteps = {} entries", config.num_train_timesteps));
    for (const double beta : config.trained_betas) {
      check(std::isfinite(beta) && beta >= 0.0 && beta <= 1.0, json, "trained_betas", fmt::format("{}", beta),
            "0 <= beta <= 1");
    }
  }
  config.prediction_type =
      read_choice(json, "prediction_type", config.prediction_type,
                  Choices<PredictionType>{{"epsilon", PredictionType::epsilon},
                                          {"v_prediction", PredictionType::v_prediction},
                                          {"sample", PredictionType::sample}});
  config.timestep_spacing =
      read_choice(json, "timestep_spacing", config.timestep_spacing,
                  Choices<TimestepSpacing>{{"linspace", TimestepSpacing::linspace},
                                           {"leading", TimestepSpacing::leading},
                                           {"trailing", TimestepSpacing::trailing}});
  config.steps_offset = json.get<int>("steps_offset", config.steps_offset);
  check(config.steps_offset >= 0, json, "steps_offset", std::to_string(config.steps_offset), "at least 0");
  // Dynamic thresholding is for pixel-space models; latent diffusion never turns it on.
  if (json.get<bool>("thresholding", false)) {
    throw Error("scheduler setting is not implemented in genzi",
                {.file = json.file().string(), .field = "thresholding", .value = "true", .expected = "false"});
  }
}

void read_dpm_solver_fields(const JsonConfig& json, SchedulerConfig& config) {
  config.solver_order = json.get<int>("solver_order", config.solver_order);
  check(config.solver_order >= 1 && config.solver_order <= 3, json, "solver_order", std::to_string(config.solver_order),
        "1, 2 or 3");
  // diffusers maps "deis" to dpmsolver++ and the UniPC/DEIS solver types to midpoint.
  config.algorithm_type = read_choice(json, "algorithm_type", config.algorithm_type,
                                      Choices<DpmAlgorithm>{{"dpmsolver++", DpmAlgorithm::dpmsolver_plus_plus},
                                                            {"deis", DpmAlgorithm::dpmsolver_plus_plus},
                                                            {"dpmsolver", DpmAlgorithm::dpmsolver}},
                                      {"sde-dpmsolver++", "sde-dpmsolver"});
  config.solver_type = read_choice(json, "solver_type", config.solver_type,
                                   Choices<DpmSolverType>{{"midpoint", DpmSolverType::midpoint},
                                                          {"logrho", DpmSolverType::midpoint},
                                                          {"bh1", DpmSolverType::midpoint},
                                                          {"bh2", DpmSolverType::midpoint},
                                                          {"heun", DpmSolverType::heun}});
  config.lower_order_final = json.get<bool>("lower_order_final", config.lower_order_final);
  config.use_karras_sigmas = json.get<bool>("use_karras_sigmas", config.use_karras_sigmas);
  config.lambda_min_clipped = json.get<double>("lambda_min_clipped", config.lambda_min_clipped);
  check(!std::isnan(config.lambda_min_clipped), json, "lambda_min_clipped", "nan", "a number");
  // Any other variance type (DDPM's "fixed_small", ...) means the output has no variance channels.
  const std::string variance = json.get<std::string>("variance_type", "");
  config.variance_type = variance == "learned"         ? VarianceType::learned
                         : variance == "learned_range" ? VarianceType::learned_range
                                                       : VarianceType::none;
}

void read_ddim_fields(const JsonConfig& json, SchedulerConfig& config) {
  config.clip_sample = json.get<bool>("clip_sample", config.clip_sample);
  config.clip_sample_range = json.get<double>("clip_sample_range", config.clip_sample_range);
  check(std::isfinite(config.clip_sample_range) && config.clip_sample_range > 0.0, json, "clip_sample_range",
        fmt::format("{}", config.clip_sample_range), "a positive number");
  config.set_alpha_to_one = json.get<bool>("set_alpha_to_one", config.set_alpha_to_one);
  config.rescale_betas_zero_snr = json.get<bool>("rescale_betas_zero_snr", config.rescale_betas_zero_snr);
}

}  // namespace

SchedulerKind scheduler_kind_from_name(const std::string& name) {
  if (name == "dpm_solver_multistep" || name == "DPMSolverMultistepScheduler") return SchedulerKind::dpm_solver_multistep;
  if (name == "ddim" || name == "DDIMScheduler") return SchedulerKind::ddim;
  throw Error("unknown scheduler", {.field = "scheduler", .value = name, .expected = "\"dpm_solver_multistep\" or \"ddim\""});
}

const char* scheduler_kind_name(SchedulerKind kind) {
  return kind == SchedulerKind::ddim ? "ddim" : "dpm_solver_multistep";
}

SchedulerConfig default_scheduler_config(SchedulerKind kind) {
  SchedulerConfig config;
  config.kind = kind;
  if (kind == SchedulerKind::ddim) config.timestep_spacing = TimestepSpacing::leading;
  return config;
}

SchedulerConfig scheduler_config_from_json(const JsonConfig& json, SchedulerKind kind) {
  SchedulerConfig config = default_scheduler_config(kind);
  config.source = json.file().string();
  read_shared_fields(json, config);
  if (kind == SchedulerKind::dpm_solver_multistep) {
    read_dpm_solver_fields(json, config);
  } else {
    read_ddim_fields(json, config);
  }
  return config;
}

SchedulerConfig read_scheduler_config(const std::filesystem::path& file, SchedulerKind kind) {
  return scheduler_config_from_json(read_json_config(file), kind);
}

}  // namespace genzi::nn
