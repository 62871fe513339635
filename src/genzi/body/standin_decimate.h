#pragma once
// Brings the dense surface-nets mesh down to the vertex budget: quadric-error edge collapses (Garland and
// Heckbert) ordered by edge length relative to a target-length field, so the result is close to uniform at
// the local target size (fine on the hands and face, coarse on the trunk) instead of QEM's long slivers on
// the cylinders of the limbs. A collapse is refused when it would break the manifold (link condition),
// flip or crush a triangle, or leave an edge longer than the local target.
#include <Eigen/Core>
#include <functional>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

struct DecimateOptions {
  std::function<double(const Eigen::Vector3d&)> target_edge;  // metres, at a point
  double max_edge_factor = 1.3;  // no edge longer than this times the target after a collapse
  double min_quality = 0.25;     // 4 sqrt(3) area / sum of squared edge lengths, 1 for equilateral
  double max_normal_turn_cos = 0.5;  // a face's normal may turn by at most 60 degrees in one collapse
};

// Collapses edges until none can go; returns the mesh with its vertices renumbered in their old order.
void decimate(SurfaceMesh& mesh, const DecimateOptions& options);

// Tangential Laplacian relaxation towards evenly spread vertices, each step followed by `project` (onto the
// true surface). A move that would turn a face's normal by more than 60 degrees is skipped.
void relax(SurfaceMesh& mesh, int iterations, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& project);

}  // namespace genzi::body::standin
