#pragma once
// Physical plausibility of one body against a scene SDF (reference-spec §8.3, GenZI's PhysicalMetric):
// psi is the trilinear SDF sample at each vertex (scene::sample, align_corners = True, border clamping).
#include <Eigen/Core>
#include <cstddef>
#include <span>

#include "genzi/scene/sdf.h"

namespace genzi::eval {

struct PhysicalMetrics {
  double non_collision = 0.0;        // fraction of vertices with psi >= 0 ("≥", as GenZI and COINS count)
  double contact = 0.0;              // 1 if any vertex has psi <= contact_thresh, else 0
  double min_psi = 0.0;              // the smallest sampled psi (metres; negative = deepest penetration)
  std::size_t num_penetrating = 0;   // vertices with psi < 0
  std::size_t num_vertices = 0;
};

// contact_thresh is 0 in the reference evaluation. Throws genzi::Error when vertices is empty, a vertex is not
// finite, or the grid does not validate.
PhysicalMetrics physical_metrics(const scene::SdfGrid& sdf, std::span<const Eigen::Vector3f> vertices,
                                 double contact_thresh = 0.0);

}  // namespace genzi::eval
