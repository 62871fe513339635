#include "genzi/eval/physical.h"

#include <algorithm>
#include <limits>
#include <string>

#include "genzi/core/error.h"

namespace genzi::eval {

PhysicalMetrics physical_metrics(const scene::SdfGrid& sdf, std::span<const Eigen::Vector3f> vertices,
                                 double contact_thresh) {
  scene::validate(sdf, "scene SDF");
  require(!vertices.empty(), "physical metrics need at least one body vertex",
          {.field = "vertices", .value = "0 vertices", .expected = ">= 1 vertex"});

  PhysicalMetrics metrics;
  metrics.num_vertices = vertices.size();
  std::size_t num_free = 0;
  double min_psi = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    require(vertices[i].allFinite(), "body vertex is not finite",
            {.field = "vertices[" + std::to_string(i) + "]", .expected = "finite coordinates"});
    const double psi = scene::sample(sdf, vertices[i]);
    if (psi >= 0.0) ++num_free;
    if (psi < 0.0) ++metrics.num_penetrating;
    min_psi = std::min(min_psi, psi);
  }
  metrics.non_collision = static_cast<double>(num_free) / static_cast<double>(vertices.size());
  metrics.min_psi = min_psi;
  metrics.contact = min_psi <= contact_thresh ? 1.0 : 0.0;
  return metrics;
}

}  // namespace genzi::eval
