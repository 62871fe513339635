#include "genzi/lift/energies.h"

#include <torch/types.h>

#include <string>

#include "genzi/body/robust.h"
#include "genzi/core/error.h"

namespace genzi::lift {

namespace {

std::string shape_of(const at::Tensor& t) {
  std::string out = "(";
  for (int64_t d = 0; d < t.dim(); ++d) out += (d ? ", " : "") + std::to_string(t.size(d));
  return out + ")";
}

}  // namespace

at::Tensor view_count_energy(const at::Tensor& view_weights, double tau) {
  require(view_weights.dim() == 1, "view weights must be one per view",
          {.field = "view_weights", .value = shape_of(view_weights), .expected = "(Kv)"});
  return torch::relu(tau - view_weights.sum());
}

at::Tensor joint2d_energy(const at::Tensor& projected, const at::Tensor& targets, const at::Tensor& confidences,
                          const at::Tensor& view_weights, double rho0) {
  require(projected.dim() == 3 && projected.size(2) == 2 && projected.sizes() == targets.sizes(),
          "projected and detected joints must both be (Kv, J, 2)",
          {.field = "targets", .value = shape_of(projected) + " and " + shape_of(targets), .expected = "(Kv, J, 2) twice"});
  require(confidences.dim() == 2 && confidences.size(0) == projected.size(0) && confidences.size(1) == projected.size(1),
          "joint confidences must be (Kv, J)",
          {.field = "confidences", .value = shape_of(confidences), .expected = "(Kv, J) matching the joints"});
  require(view_weights.dim() == 1 && view_weights.size(0) == projected.size(0), "view weights must be one per view",
          {.field = "view_weights", .value = shape_of(view_weights), .expected = "(Kv) matching the joints"});
  // Per coordinate, then summed over x, y and weighted by the raw detection score (spec §6.5 item 2).
  const at::Tensor per_view = (body::geman_mcclure(projected - targets, rho0).sum(2) * confidences).sum(1);
  return (view_weights / view_weights.sum() * per_view).sum();
}

SceneEnergies scene_energies(const at::Tensor& sdf_values, double theta) {
  require(sdf_values.dim() == 1 && sdf_values.size(0) > 0, "SDF values must be one per vertex",
          {.field = "sdf_values", .value = shape_of(sdf_values), .expected = "(V) with V > 0"});
  SceneEnergies out;
  // Masking (not clamping) keeps a vertex exactly at theta out of the gradient, as the reference's masked mean does.
  const at::Tensor penetrating = sdf_values < theta;
  out.penetrating = penetrating.sum().item<int64_t>();
  const at::Tensor zero = torch::zeros({}, sdf_values.options());
  if (out.penetrating > 0) {
    out.intersect = torch::where(penetrating, theta - sdf_values, zero).sum() / double(out.penetrating);
    out.nocontact = zero;
  } else {
    out.intersect = zero;
    out.nocontact = sdf_values.min() - theta;
  }
  return out;
}

at::Tensor floating_energy(const at::Tensor& transl, double point_z) {
  require(transl.dim() >= 1 && transl.size(-1) == 3, "translation must end in x, y, z",
          {.field = "transl", .value = shape_of(transl), .expected = "(3) or (B, 3)"});
  return torch::sigmoid(10.0 * (transl.select(-1, 2) - point_z)).mean();
}

at::Tensor joint3d_energy(const at::Tensor& joints, const at::Tensor& joints_init, double rho0) {
  require(joints.dim() == 2 && joints.size(1) == 3 && joints.sizes() == joints_init.sizes(),
          "joints and the prior's joints must both be (N, 3)",
          {.field = "joints_init", .value = shape_of(joints) + " and " + shape_of(joints_init), .expected = "(N, 3) twice"});
  return body::geman_mcclure(joints - joints_init, rho0).sum(1).mean();
}

}  // namespace genzi::lift
