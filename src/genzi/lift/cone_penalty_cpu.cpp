#include "genzi/lift/cone_penalty_cpu.h"

#include <ATen/ATen.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <torch/csrc/autograd/custom_function.h>

#include <cmath>

#include "genzi/core/error.h"

namespace genzi::lift {
namespace {

using Vec = Eigen::Vector3d;

// One receiving triangle (v0, v1, v2) against the three vertices x of an intruding one: adds
// sum phi(x)^2 to `value` and its gradient with respect to the six vertices to `grad` (v0, v1, v2, x0, x1, x2).
// The forward mirrors cone_penalty in self_penetration.cpp step by step; the backward runs those steps in reverse.
void penalise(const Vec (&v)[3], const Vec (&x)[3], const SelfPenetrationOptions& options, bool double_input,
              double& value, Vec (&grad)[6]) {
  const double sigma = options.sigma;
  const double min_doubled_area = double_input ? 1e-24 : 1e-14;
  const Vec e1 = v[1] - v[0], e2 = v[2] - v[0];
  const Vec c = e1.cross(e2);
  const double cross_sq = c.dot(c);
  // No usable normal or circumcircle: no penalty, and none of its gradient.
  if (!(cross_sq > min_doubled_area * min_doubled_area)) return;
  const double cn = std::sqrt(cross_sq);
  const Vec n = c / cn;
  const Vec alpha = v[0] - v[2], beta = v[1] - v[2];
  const double a2 = alpha.dot(alpha), b2 = beta.dot(beta);
  const Vec t = a2 * beta - b2 * alpha;
  const Vec u = alpha.cross(beta);
  const Vec k = t.cross(u);
  const double d = 2 * cross_sq;
  const Vec centre = v[2] + k / d;
  const Vec gamma = alpha - beta;
  const double gg = gamma.dot(gamma);
  const double q = gg * a2 * b2;
  const double sq = q > 0 ? std::sqrt(q) : 0.0;
  const double r = sq / (2 * cn);
  const double upper = options.penalize_outside ? sigma : 0.0;

  // Gradients of the triangle's derived quantities, summed over the three points.
  Vec g_centre = Vec::Zero(), g_n = Vec::Zero();
  double g_r = 0;
  bool any = false;
  for (int p = 0; p < 3; ++p) {
    const Vec o = x[p] - centre;
    const double h = o.dot(n);
    if (!(h < upper && h > -options.linear_max)) continue;
    const Vec radial = o - h * n;
    const double radial_sq = radial.dot(radial);
    const double s = radial_sq > 0 ? std::sqrt(radial_sq) : 0.0;
    const double den = r * (1 - h / sigma) + 1e-6;
    const double ad = s / den;
    if (!(ad < 1)) continue;
    const bool linear = h <= -sigma;
    const double psi = linear ? -h + 1 - sigma
                              : -(1 - 2 * sigma) / (4 * sigma * sigma) * h * h - h / (2 * sigma) + (3 - 2 * sigma) / 4;
    const double w = (1 - ad) * psi;
    const double w2 = w * w, w4 = w2 * w2;
    value += w4 * w4;  // phi^2 = w^8
    any = true;

    const double g_w = 8 * w4 * w2 * w;
    const double g_ad = -psi * g_w;
    const double g_psi = (1 - ad) * g_w;
    double g_h = g_psi * (linear ? -1.0 : -(1 - 2 * sigma) / (2 * sigma * sigma) * h - 1 / (2 * sigma));
    const double g_s = g_ad / den;
    const double g_den = -g_ad * s / (den * den);
    g_r += g_den * (1 - h / sigma);
    g_h += g_den * (-r / sigma);
    const Vec g_radial = s > 0 ? Vec(g_s / s * radial) : Vec::Zero();
    Vec g_o = g_radial;
    g_h -= g_radial.dot(n);
    g_n += -h * g_radial;
    g_o += g_h * n;
    g_n += g_h * o;
    grad[3 + p] += g_o;
    g_centre -= g_o;
  }
  if (!any) return;

  // r = sq / (2 cn)
  double g_cn = -g_r * sq / (2 * cn * cn);
  const double g_q = q > 0 ? g_r / (2 * cn) / (2 * sq) : 0.0;
  const double g_gg = g_q * a2 * b2;
  double g_a2 = g_q * gg * b2, g_b2 = g_q * gg * a2;
  const Vec g_gamma = 2 * g_gg * gamma;
  Vec g_alpha = g_gamma, g_beta = -g_gamma;
  // centre = v2 + k / d
  grad[2] += g_centre;
  const Vec g_k = g_centre / d;
  const double g_d = -g_centre.dot(k) / (d * d);
  double g_cross_sq = 2 * g_d;
  // k = t x u, u = alpha x beta
  const Vec g_t = u.cross(g_k), g_u = g_k.cross(t);
  g_alpha += beta.cross(g_u);
  g_beta += g_u.cross(alpha);
  // t = a2 beta - b2 alpha
  g_a2 += g_t.dot(beta);
  g_b2 -= g_t.dot(alpha);
  g_beta += a2 * g_t;
  g_alpha -= b2 * g_t;
  g_alpha += 2 * g_a2 * alpha;
  g_beta += 2 * g_b2 * beta;
  // n = c / cn, cn = sqrt(cross_sq), cross_sq = c . c
  Vec g_c = g_n / cn;
  g_cn -= g_n.dot(c) / (cn * cn);
  g_cross_sq += g_cn / (2 * cn);
  g_c += 2 * g_cross_sq * c;
  // c = e1 x e2
  const Vec g_e1 = e2.cross(g_c), g_e2 = g_c.cross(e1);
  grad[1] += g_e1 + g_beta;
  grad[2] += g_e2 - g_alpha - g_beta;
  grad[0] += -g_e1 - g_e2 + g_alpha;
}

struct ConePenaltyNode : torch::autograd::Function<ConePenaltyNode> {
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& vertices,
                            const at::Tensor& corners, const SelfPenetrationOptions* options) {
    const at::Tensor points = vertices.detach().to(at::kDouble).contiguous();
    const at::Tensor index = corners.contiguous();
    at::Tensor gradient = at::zeros_like(points);
    const double* pv = points.data_ptr<double>();
    const int64_t* ci = index.data_ptr<int64_t>();
    double* g = gradient.data_ptr<double>();
    const bool double_input = vertices.scalar_type() == at::kDouble;
    double value = 0;
    for (int64_t pair = 0; pair < index.size(0); ++pair) {
      const int64_t* ids = ci + 6 * pair;
      Vec v[3], x[3], grad[6];
      for (int i = 0; i < 3; ++i) {
        v[i] = Eigen::Map<const Vec>(pv + 3 * ids[i]);
        x[i] = Eigen::Map<const Vec>(pv + 3 * ids[3 + i]);
      }
      for (Vec& gi : grad) gi.setZero();
      penalise(v, x, *options, double_input, value, grad);
      for (int i = 0; i < 6; ++i) Eigen::Map<Vec>(g + 3 * ids[i]) += grad[i];
    }
    ctx->save_for_backward({gradient.to(vertices.scalar_type())});
    return at::scalar_tensor(value, vertices.options());
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_value) {
    require(!at::GradMode::is_enabled(), "second derivatives of the self-penetration penalty are not available on the CPU",
            {.field = "create_graph", .value = "true", .expected = "false"});
    const at::Tensor gradient = ctx->get_saved_variables()[0];
    return {grad_value[0] * gradient, at::Tensor(), at::Tensor()};
  }
};

}  // namespace

at::Tensor cone_penalty_on_cpu(const at::Tensor& vertices, const at::Tensor& corners,
                               const SelfPenetrationOptions& options) {
  return ConePenaltyNode::apply(vertices, corners.to(at::kLong), &options);
}

}  // namespace genzi::lift
