#pragma once
// The stand-in's skin: the implicit body (standin_shape.h) meshed by surface nets, decimated to a target
// edge length that is fine on the hands (6 mm), face, ears and toes and coarse on the trunk and limbs
// (24 mm), relaxed, and with every vertex projected back onto the implicit surface.
#include <Eigen/Core>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

class BodyShape;

// Target edge length of the final mesh at a rest-pose point (metres).
double target_edge_length(const Eigen::Vector3d& p);

SurfaceMesh build_surface(const BodyShape& shape);

}  // namespace genzi::body::standin
