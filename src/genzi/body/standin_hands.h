#pragma once
// The stand-in's hand pose space in MANO's layout (hands_components (45, 45), rows are components over the
// 15 hand joints' axis-angles in smplx's order index, middle, pinky, ring, thumb; hands_mean (45)).
// Instead of learned PCA the rows are an orthonormal basis whose leading components mean something:
//   0 curl every finger and the thumb, 1 spread the fingers, 2 thumb across the palm, 3 curl all but the
//   index (pointing), 4 curl the middle and distal joints only (a hook), 5 curl the ring and pinky
// and the remaining 39 complete the basis (Gram-Schmidt over the axis-angle coordinates). With smplx's
// default 6 PCA components every one of those is reachable. The mean is a relaxed hand: fingers curled
// 0.15-0.3 rad per joint, more towards the pinky, the thumb a little in. The right hand mirrors the left
// (axis-angle (x, y, z) -> (x, -y, -z)).
#include <Eigen/Core>

namespace genzi::body::standin {

struct HandPoseSpace {
  Eigen::Matrix<double, 45, 45> components;  // rows
  Eigen::Matrix<double, 45, 1> mean;
};

HandPoseSpace hand_pose_space(bool left);

}  // namespace genzi::body::standin
