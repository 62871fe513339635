#pragma once
// Autograd against central finite differences, in float64, for the tests of any module.
#include <ATen/ATen.h>
#include <torch/types.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace genzi::test {

// Max |autograd - central difference| of f(x) (a scalar) over every coordinate of the float64 tensor x0.
inline double gradient_error(const std::function<at::Tensor(const at::Tensor&)>& f, const at::Tensor& x0,
                             double h = 1e-6) {
  at::Tensor x = x0.clone().requires_grad_(true);
  f(x).backward();
  const at::Tensor analytic = x.grad().reshape({-1});
  const at::Tensor flat = x0.clone().reshape({-1});
  double worst = 0.0;
  for (int64_t i = 0; i < flat.numel(); ++i) {
    at::Tensor plus = flat.clone(), minus = flat.clone();
    plus[i] += h;
    minus[i] -= h;
    const double numeric =
        (f(plus.view(x0.sizes())).item<double>() - f(minus.view(x0.sizes())).item<double>()) / (2 * h);
    worst = std::max(worst, std::abs(numeric - analytic[i].item<double>()));
  }
  return worst;
}

}  // namespace genzi::test
