#pragma once
// numpy's legacy RandomState Gaussian stream, so values the reference draws with np.random are reproduced
// bit for bit: MT19937 seeded by init_genrand(seed) (std::mt19937 seeds the same way), 53-bit doubles
// random_sample = ((a >> 5) * 2^26 + (b >> 6)) / 2^53 from two 32-bit draws a, b, and the polar Box-Muller
// method of legacy_gauss, which returns f * x2 and keeps f * x1 for the next call.
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace genzi::body {

class NumpyLegacyRandom {
 public:
  explicit NumpyLegacyRandom(std::uint32_t seed) : engine_(seed) {}
  double random_sample();  // [0, 1)
  double gauss();          // standard normal
  std::vector<double> randn(std::size_t count);  // numpy.random.RandomState(seed).randn(count)

 private:
  std::mt19937 engine_;
  bool has_gauss_ = false;
  double gauss_ = 0.0;
};

}  // namespace genzi::body
