#pragma once
// Differentiable SDF sampling with libtorch: the same arithmetic as the CPU sampler (sdf.h, reference-spec
// §7.2), written with tensor ops so autograd gives d value / d point. Works on any device the values live on.
//
// On the CPU each point goes through the CPU sampler itself (sample_with_gradient: value and gradient in one
// pass, on ATen's threads) inside one autograd node: as some 60 tensor ops over SMPL-X's 10,475 vertices, forward
// and backward took 4.6 ms a fit step (genzi_scene_bench BM_SdfSampleBackward). On other devices it is an explicit
// trilinear gather rather than at::grid_sampler: the CPU sampler's float32 operation order can be mirrored
// exactly, it needs no [z, y, x] coordinate swap, and its clamp (border padding) gives the same zero gradient
// along clamped axes.
#include <ATen/core/Tensor.h>
#include <c10/core/Device.h>

#include <array>
#include <memory>

#include "genzi/scene/sdf.h"

namespace genzi::scene {

// How sample() computes: the CPU sampler per point where the grid lives on the CPU, tensor ops elsewhere.
// tensor_ops on the CPU exists so that the other devices' arithmetic is tested on machines without them.
enum class SdfSampling { automatic, tensor_ops };

class SdfTensor {
 public:
  // Copies the grid's values to `device` (validated first: genzi::Error on a malformed grid).
  SdfTensor(const SdfGrid& grid, c10::Device device, SdfSampling sampling = SdfSampling::automatic);

  // points: [N, 3] or [B, N, 3], any floating dtype (computed in float32), on device(); result: [N] or [B, N]
  // float32, differentiable with respect to points (first derivatives only: the CPU sampler's backward refuses
  // create_graph with a genzi::Error). genzi::Error on a wrong shape, dtype or device.
  at::Tensor sample(const at::Tensor& points) const;

  c10::Device device() const;
  const at::Tensor& values() const { return values_; }  // [dim_x, dim_y, dim_z] float32

 private:
  std::shared_ptr<const SdfGrid> cpu_grid_;  // set when the CPU sampler runs: the grid it reads (values_ views it)
  at::Tensor values_;
  at::Tensor min_;     // [3] float32
  at::Tensor extent_;  // [3] max - min, float32
  at::Tensor last_;    // [3] dim - 1, float32
  std::array<std::int64_t, 3> dims_{};
};

// One-off sampling: uploads the grid to points.device() on every call; keep an SdfTensor for repeated use.
at::Tensor sample_sdf(const SdfGrid& grid, const at::Tensor& points);

}  // namespace genzi::scene
