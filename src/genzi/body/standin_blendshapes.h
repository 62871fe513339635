#pragma once
// The stand-in's shape space: 10 body directions with a meaning, then 10 expression directions, as vertex
// displacements per unit coefficient (smplx's v1.0 layout: shapedirs (V, 3, 20), expression at 10..19).
// One unit is about one standard deviation of an adult population:
//   0 height        +7 cm stature: uniform scale about the point between the soles
//   1 weight        +8 % girth of trunk, thighs and upper arms (radially from each bone), less elsewhere
//   2 shoulders     +1.2 cm per side: the collar bones lengthen, the arms move out
//   3 hips          +1.0 cm per side: the pelvis widens, the legs move out
//   4 arm length    +1.4 cm upper arm, +1.2 cm forearm
//   5 leg length    +2.2 cm thigh, +1.8 cm shank
//   6 head size     +4.5 % head and face, scaled about the head joint
//   7 torso length  +1 cm on each of spine1-2, spine2-3 and spine3-neck
//   8 chest depth   +6 % front-to-back on the chest
//   9 belly         +2 cm forward at the navel, fading over ~10 cm
// Length and width directions are blends (by the skinning weights) of per-bone affine edits propagated
// down the tree, so the regressed joints move with them. Every body direction keeps the soles on the
// floor (the mean sole displacement is taken off).
// Expressions, small local face fields: 0 jaw open, 1 smile, 2 frown, 3 brows up, 4 brows together,
// 5 pucker, 6 cheeks puff, 7 eyelids down, 8 left smirk, 9 right smirk.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

class BodyShape;

inline constexpr int kBodyShapes = 10;
inline constexpr int kExpressions = 10;
using Displacement = std::vector<Eigen::Vector3d>;  // one per vertex

// Directions 0..9 body, 10..19 expression.
std::array<Displacement, kBodyShapes + kExpressions> shape_directions(const BodyShape& shape, const SurfaceMesh& mesh,
                                                                      const Eigen::MatrixXd& weights);

}  // namespace genzi::body::standin
