#pragma once
// A signed distance field on a regular grid, as PROX and GenZI store it, and its CPU sampler.
//
// Layout: values[(ix * dim_y + iy) * dim_z + iz] (x slowest, z fastest: PROX's [ix][iy][iz]).
// Grid nodes: node (i, j, k) sits at min + (i, j, k) * (max - min) / (dim - 1), so the first and last nodes lie
// on min and max (grid_sample's align_corners = True, as GenZI and COINS sample it).
// Sampling (reference-spec §7.2): u = (p - min) / (max - min) * (dim - 1), clamped to [0, dim - 1] per axis
// (border padding), then trilinear interpolation, all in float32. The gradient is the derivative of that
// trilinear form and is zero along an axis whose coordinate was clamped (the point is outside the box there).
// Negative values are inside geometry, positive values free space; metres, world frame.
//
// PROX's own files define voxel_size = (max - min) / dim and its fitting code samples with align_corners =
// False, which puts node i at min + (i + 0.5) * (max - min) / dim: half a voxel (1-3 cm for rooms at 256^3) away
// from the align_corners reading. read_prox_sdf (prox_sdf.h) can take either reading and converts it to the one
// convention here, so SdfGrid itself has no convention flag.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace genzi::scene {

struct SdfGrid {
  Eigen::Vector3d min{0, 0, 0};  // world position of node (0, 0, 0), metres
  Eigen::Vector3d max{0, 0, 0};  // world position of node (dim_x - 1, dim_y - 1, dim_z - 1)
  int dim_x = 0, dim_y = 0, dim_z = 0;
  std::vector<float> values;  // signed distances (metres), [ix][iy][iz]

  std::size_t num_voxels() const {
    return static_cast<std::size_t>(dim_x) * static_cast<std::size_t>(dim_y) * static_cast<std::size_t>(dim_z);
  }
  std::size_t index(int ix, int iy, int iz) const {
    return (static_cast<std::size_t>(ix) * static_cast<std::size_t>(dim_y) + static_cast<std::size_t>(iy)) *
               static_cast<std::size_t>(dim_z) +
           static_cast<std::size_t>(iz);
  }
  float at(int ix, int iy, int iz) const { return values[index(ix, iy, iz)]; }
  // Node spacing per axis (metres).
  Eigen::Vector3d spacing() const;
  Eigen::Vector3d node(int ix, int iy, int iz) const;
};

// Throws genzi::Error (naming `origin`) unless every dim is >= 2, max > min on every axis, all of them finite,
// and values holds dim_x * dim_y * dim_z entries.
void validate(const SdfGrid& grid, const std::string& origin);

// The sampled value at world point p (see the header comment for the exact arithmetic).
float sample(const SdfGrid& grid, const Eigen::Vector3f& p);

struct SdfSample {
  float value = 0.f;
  Eigen::Vector3f gradient{0.f, 0.f, 0.f};  // d value / d p, zero along clamped axes
};
SdfSample sample_with_gradient(const SdfGrid& grid, const Eigen::Vector3f& p);

}  // namespace genzi::scene
