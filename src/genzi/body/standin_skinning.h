#pragma once
// Skinning weights for the stand-in by bone heat (Baran and Popovic's Pinocchio): each vertex belongs to
// the joint whose primitive it lies on (BodyShape::part_at), and each joint's weight is the steady heat
// that the mesh Laplacian spreads from its own vertices, -Lap w_j + H (w_j - p_j) = 0 with H = 1 / d^2
// (d: distance to that vertex's bone). The falloff is as wide as the limb is thick, so elbows and knees
// bend over a band of about one radius, and the weights follow the surface (fingers do not leak into
// their neighbours through the air). At most four joints per vertex are kept, renormalised.
#include <Eigen/Core>
#include <vector>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

inline constexpr int kMaxInfluences = 4;

// (V, 55) weights: non-negative, rows summing to 1, at most kMaxInfluences non-zero per row.
// `parts` gives each vertex's joint.
Eigen::MatrixXd skinning_weights(const SurfaceMesh& mesh, const std::vector<int>& parts);

}  // namespace genzi::body::standin
