#include "genzi/scene/sdf_torch.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <string>

#include "genzi/core/error.h"

namespace genzi::scene {
namespace {

std::string shape_text(const at::Tensor& t) {
  std::string out = "[";
  for (std::int64_t d = 0; d < t.dim(); ++d) {
    if (d) out += ", ";
    out += std::to_string(t.size(d));
  }
  out += "]";
  return out;
}

// The CPU sampler per point: the values, with the gradients kept for the backward pass (a product with them).
struct CpuSampler : torch::autograd::Function<CpuSampler> {
  // points: [M, 3] float32, contiguous, on the CPU.
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& points, const SdfGrid* grid) {
    const int64_t count = points.size(0);
    at::Tensor values = at::empty({count}, points.options());
    at::Tensor gradients = at::empty({count, 3}, points.options());
    const float* p = points.data_ptr<float>();
    float* v = values.data_ptr<float>();
    float* g = gradients.data_ptr<float>();
    at::parallel_for(0, count, 2048, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const SdfSample s = sample_with_gradient(*grid, Eigen::Vector3f(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
        v[i] = s.value;
        for (int k = 0; k < 3; ++k) g[3 * i + k] = s.gradient[k];
      }
    });
    ctx->save_for_backward({gradients});
    return values;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_values) {
    // The saved gradients are constants to autograd: a graph of this backward would give wrong second derivatives.
    require(!at::GradMode::is_enabled(), "second derivatives of the SDF sampler are not available on the CPU",
            {.field = "create_graph", .value = "true", .expected = "false"});
    const at::Tensor gradients = ctx->get_saved_variables()[0];
    // Exactly 0 along clamped axes whatever flows in (inf or NaN too), as a clamp's backward gives.
    return {at::where(gradients == 0, at::zeros({}, gradients.options()), grad_values[0].unsqueeze(1) * gradients),
            at::Tensor()};
  }
};

}  // namespace

SdfTensor::SdfTensor(const SdfGrid& grid, c10::Device device, SdfSampling sampling) {
  validate(grid, "SDF grid");
  dims_ = {grid.dim_x, grid.dim_y, grid.dim_z};
  const auto cpu_float = at::TensorOptions().dtype(at::kFloat);
  if (device.is_cpu() && sampling == SdfSampling::automatic) {
    cpu_grid_ = std::make_shared<const SdfGrid>(grid);
    // The view keeps the grid alive, so values() may outlive this object.
    values_ = at::from_blob(const_cast<float*>(cpu_grid_->values.data()), {dims_[0], dims_[1], dims_[2]},
                            [keep = cpu_grid_](void*) {}, cpu_float);
  } else {
    values_ = at::from_blob(const_cast<float*>(grid.values.data()), {dims_[0], dims_[1], dims_[2]}, cpu_float)
                  .to(device, /*non_blocking=*/false, /*copy=*/true);
  }
  // The CPU sampler rounds min and max to float first and subtracts in float: the same here.
  const float min[3] = {static_cast<float>(grid.min.x()), static_cast<float>(grid.min.y()),
                        static_cast<float>(grid.min.z())};
  const float max[3] = {static_cast<float>(grid.max.x()), static_cast<float>(grid.max.y()),
                        static_cast<float>(grid.max.z())};
  const float last[3] = {static_cast<float>(dims_[0] - 1), static_cast<float>(dims_[1] - 1),
                         static_cast<float>(dims_[2] - 1)};
  min_ = at::from_blob(const_cast<float*>(min), {3}, cpu_float).to(device, false, true);
  const at::Tensor max_t = at::from_blob(const_cast<float*>(max), {3}, cpu_float).to(device, false, true);
  extent_ = max_t - min_;
  last_ = at::from_blob(const_cast<float*>(last), {3}, cpu_float).to(device, false, true);
}

c10::Device SdfTensor::device() const { return values_.device(); }

at::Tensor SdfTensor::sample(const at::Tensor& points) const {
  if (!points.defined() || (points.dim() != 2 && points.dim() != 3) || points.size(-1) != 3) {
    throw Error("SDF sample points must be [N, 3] or [B, N, 3]",
                {.field = "points", .value = points.defined() ? shape_text(points) : "undefined",
                 .expected = "[N, 3] or [B, N, 3]"});
  }
  if (!points.is_floating_point()) {
    throw Error("SDF sample points must be floating point",
                {.field = "points", .value = std::string(c10::toString(points.scalar_type())), .expected = "float"});
  }
  if (points.device() != values_.device()) {
    throw Error("SDF sample points are on another device than the SDF",
                {.field = "points", .value = points.device().str(), .expected = values_.device().str()});
  }
  const at::Tensor p = points.to(at::kFloat).reshape({-1, 3});  // [M, 3]
  std::vector<std::int64_t> shape(points.sizes().begin(), points.sizes().end() - 1);
  if (cpu_grid_) return CpuSampler::apply(p.contiguous(), cpu_grid_.get()).reshape(shape);
  const at::Tensor u = (p - min_) / extent_ * last_;             // [M, 3] continuous node coordinates
  // Border padding; clamp passes the gradient where min <= u <= max and blocks it outside, like the CPU sampler.
  const at::Tensor clamped = at::clamp(u, at::zeros_like(last_), last_);
  // [M, 3] lower node; a NaN coordinate reads cell 0 (its value comes out NaN) rather than an invalid index.
  const at::Tensor cell = at::nan_to_num(at::minimum(at::floor(clamped.detach()), last_ - 1), 0.0);
  const at::Tensor f = clamped - cell;                                          // [M, 3] in [0, 1]
  const at::Tensor index = cell.to(at::kLong);
  const at::Tensor base = index.select(1, 0) * (dims_[1] * dims_[2]) + index.select(1, 1) * dims_[2] +
                          index.select(1, 2);  // [M]
  const at::Tensor flat = values_.reshape({-1});
  const at::Tensor fx = f.select(1, 0), fy = f.select(1, 1), fz = f.select(1, 2);
  const at::Tensor wx[2] = {1 - fx, fx}, wy[2] = {1 - fy, fy}, wz[2] = {1 - fz, fz};
  at::Tensor out;
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dz = 0; dz < 2; ++dz) {
        const at::Tensor corner = at::take(flat, base + (dx * dims_[1] * dims_[2] + dy * dims_[2] + dz));
        const at::Tensor term = wx[dx] * wy[dy] * wz[dz] * corner;
        out = out.defined() ? out + term : term;
      }
    }
  }
  return out.reshape(shape);
}

at::Tensor sample_sdf(const SdfGrid& grid, const at::Tensor& points) {
  return SdfTensor(grid, points.device()).sample(points);
}

}  // namespace genzi::scene
