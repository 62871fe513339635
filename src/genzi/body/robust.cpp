#include "genzi/body/robust.h"

#include <torch/types.h>

#include <string>

#include "genzi/core/error.h"

namespace genzi::body {

at::Tensor geman_mcclure(const at::Tensor& residual, double rho0) {
  require(rho0 > 0, "Geman-McClure scale must be positive", {.field = "rho0", .value = std::to_string(rho0)});
  const double rho2 = rho0 * rho0;
  const at::Tensor r2 = residual * residual;
  return rho2 * r2 / (r2 + rho2);
}

}  // namespace genzi::body
