#pragma once
// Where the stand-in's face landmarks and extra joints sit on its mesh.
//  - 51 static face landmarks in smplx's order (the iBUG 68 layout without the 17 contour points,
//    left/right as the subject's: right eyebrow 5, left eyebrow 5, nose bridge 4, nostrils 5, right eye 6,
//    left eye 6, outer lips 12, inner lips 8), designed as (x, y) on the face, dropped onto its front
//    along -z and stored as a triangle plus barycentric coordinates.
//  - the 21 vertices smplx reads extra joints from, in its order: nose, right eye, left eye, right ear,
//    left ear, left big toe, left small toe, left heel, right big toe, right small toe, right heel, left
//    thumb, index, middle, ring, pinky tips, right thumb, index, middle, ring, pinky tips. Each is the
//    extreme vertex of its feature (the nose's most forward vertex, a finger's farthest along it, ...).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

class BodyShape;

inline constexpr int kLandmarks = 51;
inline constexpr int kVertexJoints = 21;

// The first point of the surface met going along -z through (x, y) from in front of the head.
Eigen::Vector3d face_point(const BodyShape& shape, double x, double y);

// The designed (x, y) of each landmark.
const std::array<Eigen::Vector2d, kLandmarks>& landmark_layout();

struct FaceLandmarks {
  std::array<int, kLandmarks> face{};
  std::array<Eigen::Vector3d, kLandmarks> bary;  // weights of the face's three corners
};
FaceLandmarks face_landmarks(const BodyShape& shape, const SurfaceMesh& mesh, const std::vector<int>& parts);

// parts: each vertex's joint (BodyShape::part_at).
std::array<int, kVertexJoints> vertex_joint_ids(const SurfaceMesh& mesh, const std::vector<int>& parts);

}  // namespace genzi::body::standin
