#pragma once
// The numpy arithmetic diffusers' set_timesteps runs, reproduced bit for bit: the integer timesteps of a schedule
// must equal diffusers' exactly, and a half-way value that rounds differently would shift a whole step.
#include <cstdint>
#include <vector>

namespace genzi::nn {

// np.linspace(start, stop, num) in float64 (i * ((stop - start) / (num - 1)) + start, the last value set to stop).
std::vector<double> numpy_linspace(double start, double stop, int num);
// np.arange(start, stop, step) with a float step: ceil((stop - start) / step) values start + i * delta, where
// delta = (start + step) - start as numpy's fill computes it.
std::vector<double> numpy_arange(double start, double stop, double step);
// np.round (half to even) then astype(int64).
std::vector<std::int64_t> round_to_int64(const std::vector<double>& values);
// timesteps[np.sort(np.unique(timesteps, return_index=True)[1])]: duplicates removed, first occurrences kept in order.
std::vector<std::int64_t> unique_in_order(const std::vector<std::int64_t>& values);

// Throws genzi::Error (field num_inference_steps) unless 1 <= num_inference_steps <= num_train_timesteps.
void require_inference_steps(int num_inference_steps, int num_train_timesteps);

}  // namespace genzi::nn
