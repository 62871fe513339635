#include "genzi/nn/timestep_spacing.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "genzi/core/error.h"

namespace genzi::nn {

std::vector<double> numpy_linspace(double start, double stop, int num) {
  std::vector<double> values(static_cast<std::size_t>(std::max(num, 0)));
  const int div = num - 1;
  const double delta = stop - start;
  const double step = div > 0 ? delta / div : 0.0;
  for (int i = 0; i < num; ++i) {
    double y = static_cast<double>(i);
    if (div > 0) {
      y = step == 0.0 ? (y / div) * delta : y * step;
    } else {
      y = y * delta;
    }
    values[static_cast<std::size_t>(i)] = y + start;
  }
  if (num > 1) values.back() = stop;
  return values;
}

std::vector<double> numpy_arange(double start, double stop, double step) {
  require(step != 0.0 && std::isfinite(step), "arange step must be finite and non-zero", {.value = fmt::format("{}", step)});
  const double length = std::ceil((stop - start) / step);
  if (!(length > 0.0)) return {};
  std::vector<double> values(static_cast<std::size_t>(length));
  values[0] = start;
  if (values.size() > 1) values[1] = start + step;
  const double delta = (start + step) - start;
  for (std::size_t i = 2; i < values.size(); ++i) values[i] = start + static_cast<double>(i) * delta;
  return values;
}

std::vector<std::int64_t> round_to_int64(const std::vector<double>& values) {
  std::vector<std::int64_t> rounded;
  rounded.reserve(values.size());
  // nearbyint in the default rounding mode is numpy's rint: ties go to the even neighbour.
  for (const double value : values) rounded.push_back(static_cast<std::int64_t>(std::nearbyint(value)));
  return rounded;
}

std::vector<std::int64_t> unique_in_order(const std::vector<std::int64_t>& values) {
  std::vector<std::int64_t> unique;
  std::set<std::int64_t> seen;
  for (const std::int64_t value : values) {
    if (seen.insert(value).second) unique.push_back(value);
  }
  return unique;
}

void require_inference_steps(int num_inference_steps, int num_train_timesteps) {
  require(num_inference_steps >= 1 && num_inference_steps <= num_train_timesteps, "bad number of inference steps",
          {.field = "num_inference_steps", .value = std::to_string(num_inference_steps),
           .expected = fmt::format("1 to num_train_timesteps = {}", num_train_timesteps)});
}

}  // namespace genzi::nn
