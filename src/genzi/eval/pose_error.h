#pragma once
// Joint-position errors of an estimated body against ground truth (the lifting benchmark's accuracy figures).
// All in the units of the input (metres in genzi); rows are joints, both matrices in the same joint order.
#include <Eigen/Core>

namespace genzi::eval {

using Joints = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// Mean Euclidean distance between corresponding joints.
double mpjpe(const Joints& estimate, const Joints& truth);

// MPJPE after aligning the estimate to the truth by the least-squares similarity transform (scale, a proper
// rotation with det = +1, translation; Umeyama 1991). Needs at least 3 joints that are not all collinear.
double pa_mpjpe(const Joints& estimate, const Joints& truth);

// Distance between the root joints (row `root`, the pelvis in SMPL-X order): the translation error.
double root_error(const Joints& estimate, const Joints& truth, Eigen::Index root = 0);

// Every check above throws genzi::Error on mismatched shapes, empty input or non-finite entries.

}  // namespace genzi::eval
