#pragma once
// The stand-in's J_regressor: for each joint, non-negative weights on the ring of vertices around it that
// sum to 1 and reproduce the rest joint exactly (row . v_template = joint), found as maximum-entropy
// coordinates (weights prior * exp(lambda . (v - joint)), lambda by Newton's method) over the nearest
// vertices, widening the ring until the joint lies inside it. Being linear, it also gives the joints of
// any shaped body from its vertices.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "genzi/body/standin_skeleton.h"

namespace genzi::body::standin {

// (55, V), dense; each row's support is the smallest nearest-vertex ring (>= 24 vertices) that encloses
// its joint.
Eigen::MatrixXd joint_regressor(const std::vector<Eigen::Vector3d>& vertices,
                                const std::array<Eigen::Vector3d, kJoints>& joints);

}  // namespace genzi::body::standin
