#include "genzi/body/rotations.h"

#include <torch/types.h>

#include <string>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"

namespace genzi::body {
namespace {

void require_trailing(const at::Tensor& t, std::initializer_list<int64_t> trailing, const char* what, const char* expected) {
  bool ok = t.defined() && t.dim() >= static_cast<int64_t>(trailing.size()) && t.is_floating_point();
  int64_t axis = t.defined() ? t.dim() - static_cast<int64_t>(trailing.size()) : 0;
  for (int64_t size : trailing) {
    if (!ok) break;
    ok = t.size(axis++) == size;
  }
  require(ok, std::string(what) + ": wrong input shape",
          {.value = t.defined() ? shape_text(t) : "undefined", .expected = expected});
}

}  // namespace

at::Tensor axis_angle_to_matrix(const at::Tensor& axis_angle) {
  require_trailing(axis_angle, {3}, "axis_angle_to_matrix", "(..., 3) floating point");
  auto leading = axis_angle.sizes().vec();
  leading.pop_back();
  const at::Tensor r = axis_angle.reshape({-1, 3});
  const at::Tensor angle = at::norm(r + 1e-8, 2, {1}, /*keepdim=*/true);  // (N, 1)
  const at::Tensor dir = r / angle;
  const at::Tensor cos = at::cos(angle).unsqueeze(1);  // (N, 1, 1)
  const at::Tensor sin = at::sin(angle).unsqueeze(1);
  const auto parts = dir.split(1, 1);
  const at::Tensor& rx = parts[0];
  const at::Tensor& ry = parts[1];
  const at::Tensor& rz = parts[2];
  const at::Tensor zeros = at::zeros_like(rx);
  const at::Tensor k = at::cat({zeros, -rz, ry, rz, zeros, -rx, -ry, rx, zeros}, 1).view({-1, 3, 3});
  const at::Tensor identity = at::eye(3, r.options()).unsqueeze(0);
  const at::Tensor matrix = identity + sin * k + (1 - cos) * at::bmm(k, k);
  leading.push_back(3);
  leading.push_back(3);
  return matrix.view(leading);
}

at::Tensor matrix_to_axis_angle(const at::Tensor& matrix) {
  require_trailing(matrix, {3, 3}, "matrix_to_axis_angle", "(..., 3, 3) floating point");
  auto leading = matrix.sizes().vec();
  leading.resize(leading.size() - 2);
  const at::Tensor m = matrix.reshape({-1, 9});
  auto e = [&](int row, int col) { return m.select(1, row * 3 + col); };
  const at::Tensor m00 = e(0, 0), m11 = e(1, 1), m22 = e(2, 2);
  // Shepperd: 4 q_k^2 = t_k for the four branches; the largest t_k is >= 1 (they sum to 4), so dividing by
  // its root is well conditioned. The others are clamped only so their unused values stay finite (where()
  // would otherwise turn their NaN gradients into NaN for the chosen branch too).
  const at::Tensor t = at::stack({1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22,
                                  1 - m00 - m11 + m22}, 1);  // (N, 4)
  const at::Tensor d21 = e(2, 1) - e(1, 2), d02 = e(0, 2) - e(2, 0), d10 = e(1, 0) - e(0, 1);
  const at::Tensor s01 = e(0, 1) + e(1, 0), s02 = e(0, 2) + e(2, 0), s12 = e(1, 2) + e(2, 1);
  // Row k holds 4 q_k * (w, x, y, z), with the branch's own component equal to t_k.
  const at::Tensor scaled = at::stack({at::stack({t.select(1, 0), d21, d02, d10}, 1),
                                       at::stack({d21, t.select(1, 1), s01, s02}, 1),
                                       at::stack({d02, s01, t.select(1, 2), s12}, 1),
                                       at::stack({d10, s02, s12, t.select(1, 3)}, 1)}, 1);  // (N, 4, 4)
  const at::Tensor candidates = scaled / (2 * at::sqrt(t.clamp_min(1e-12))).unsqueeze(2);
  const at::Tensor best = t.argmax(1).view({-1, 1, 1}).expand({-1, 1, 4});
  at::Tensor q = candidates.gather(1, best).squeeze(1);  // (N, 4) = (w, x, y, z)
  q = q / at::norm(q, 2, {1}, true);                      // tolerate slightly non-orthogonal input
  q = at::where((q.select(1, 0) < 0).unsqueeze(1), -q, q);  // w >= 0: angles in [0, pi]
  const at::Tensor w = q.select(1, 0);
  const at::Tensor v = q.narrow(1, 1, 3);
  const at::Tensor s2 = (v * v).sum(1);
  const at::Tensor tiny = s2 <= 1e-12;
  const at::Tensor s = at::sqrt(at::where(tiny, at::ones_like(s2), s2));
  const at::Tensor w_safe = at::where(tiny, w, at::ones_like(w));
  const at::Tensor factor = at::where(tiny, 2 / w_safe, 2 * at::atan2(s, w) / s);
  leading.push_back(3);
  return (v * factor.unsqueeze(1)).view(leading);
}

at::Tensor rotation_6d_to_matrix(const at::Tensor& six_d) {
  require_trailing(six_d, {6}, "rotation_6d_to_matrix", "(..., 6) floating point");
  auto shape = six_d.sizes().vec();
  shape.back() = 3;
  shape.push_back(2);
  const at::Tensor block = six_d.reshape(shape);  // (..., 3, 2), row-major
  const at::Tensor a1 = block.select(-1, 0);
  const at::Tensor a2 = block.select(-1, 1);
  // torch.nn.functional.normalize(x, dim=-1): x / max(||x||, 1e-12), as the Python side computes it.
  const auto normalize = [](const at::Tensor& x) { return x / x.norm(2, -1, true).clamp_min(1e-12); };
  const at::Tensor b1 = normalize(a1);
  const at::Tensor b2 = normalize(a2 - (b1 * a2).sum(-1, true) * b1);
  const at::Tensor b3 = at::linalg_cross(b1, b2, -1);
  return at::stack({b1, b2, b3}, -1);
}

at::Tensor matrix_to_rotation_6d(const at::Tensor& matrix) {
  require_trailing(matrix, {3, 3}, "matrix_to_rotation_6d", "(..., 3, 3) floating point");
  auto shape = matrix.sizes().vec();
  shape.resize(shape.size() - 2);
  shape.push_back(6);
  return matrix.narrow(-1, 0, 2).reshape(shape);
}

}  // namespace genzi::body
