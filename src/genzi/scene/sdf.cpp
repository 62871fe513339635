#include "genzi/scene/sdf.h"

#include <algorithm>
#include <cmath>

#include "genzi/core/error.h"

namespace genzi::scene {
namespace {

// One axis of the sampler: the cell, the fraction inside it and whether the coordinate was clamped. The
// arithmetic (float32, this operation order) is the one sdf_torch.cpp repeats with tensors.
struct AxisCoordinate {
  int cell;        // lower node, in [0, dim - 2]
  float fraction;  // in [0, 1]
  float scale;     // du/dp, or 0 when clamped
};

AxisCoordinate axis_coordinate(float p, float min, float max, int dim) {
  const float last = static_cast<float>(dim - 1);
  const float scale = last / (max - min);
  const float u = (p - min) / (max - min) * last;
  const float clamped = std::clamp(u, 0.f, last);
  const float cell = std::min(std::floor(clamped), last - 1.f);
  // NaN input stays NaN in the fraction; the clamp keeps the cell index in range either way.
  const int cell_index = std::isnan(cell) ? 0 : static_cast<int>(cell);
  return {cell_index, clamped - static_cast<float>(cell_index), (u >= 0.f && u <= last) ? scale : 0.f};
}

}  // namespace

Eigen::Vector3d SdfGrid::spacing() const {
  return (max - min).cwiseQuotient(Eigen::Vector3d(dim_x - 1, dim_y - 1, dim_z - 1));
}

Eigen::Vector3d SdfGrid::node(int ix, int iy, int iz) const {
  return min + Eigen::Vector3d(ix, iy, iz).cwiseProduct(spacing());
}

void validate(const SdfGrid& grid, const std::string& origin) {
  const int dims[3] = {grid.dim_x, grid.dim_y, grid.dim_z};
  for (int a = 0; a < 3; ++a) {
    require(dims[a] >= 2, "an SDF grid needs at least 2 nodes per axis",
            {.file = origin, .field = std::string("dim ") + "xyz"[a], .value = std::to_string(dims[a]),
             .expected = ">= 2"});
    require(std::isfinite(grid.min[a]) && std::isfinite(grid.max[a]) && grid.max[a] > grid.min[a],
            "the SDF box must have max > min on every axis",
            {.file = origin, .field = std::string("min/max ") + "xyz"[a],
             .value = std::to_string(grid.min[a]) + " .. " + std::to_string(grid.max[a]), .expected = "min < max"});
  }
  require(grid.values.size() == grid.num_voxels(), "the SDF value count does not match its dims",
          {.file = origin, .field = "values", .value = std::to_string(grid.values.size()),
           .expected = std::to_string(grid.num_voxels())});
}

SdfSample sample_with_gradient(const SdfGrid& grid, const Eigen::Vector3f& p) {
  const int dims[3] = {grid.dim_x, grid.dim_y, grid.dim_z};
  AxisCoordinate c[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = axis_coordinate(p[a], static_cast<float>(grid.min[a]), static_cast<float>(grid.max[a]), dims[a]);
  }
  float v[2][2][2];
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dz = 0; dz < 2; ++dz) v[dx][dy][dz] = grid.at(c[0].cell + dx, c[1].cell + dy, c[2].cell + dz);
    }
  }
  const float fx = c[0].fraction, fy = c[1].fraction, fz = c[2].fraction;
  const float wx[2] = {1.f - fx, fx}, wy[2] = {1.f - fy, fy}, wz[2] = {1.f - fz, fz};
  SdfSample out;
  float dvdx = 0.f, dvdy = 0.f, dvdz = 0.f;
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dz = 0; dz < 2; ++dz) {
        const float value = v[dx][dy][dz];
        out.value += wx[dx] * wy[dy] * wz[dz] * value;
        // d w / d f is -1 for the lower node and +1 for the upper one.
        dvdx += (dx ? 1.f : -1.f) * wy[dy] * wz[dz] * value;
        dvdy += wx[dx] * (dy ? 1.f : -1.f) * wz[dz] * value;
        dvdz += wx[dx] * wy[dy] * (dz ? 1.f : -1.f) * value;
      }
    }
  }
  out.gradient = Eigen::Vector3f(dvdx * c[0].scale, dvdy * c[1].scale, dvdz * c[2].scale);
  return out;
}

float sample(const SdfGrid& grid, const Eigen::Vector3f& p) { return sample_with_gradient(grid, p).value; }

}  // namespace genzi::scene
