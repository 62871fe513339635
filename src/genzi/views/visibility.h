#pragma once
// The visibility ratio of spec 2.3: render the triangle ids seen by a camera, collect the patch cells covering at
// least one pixel centre that face the eye, and divide their area by the patch's.
#include "genzi/geometry/camera.h"
#include "genzi/scene/local_patch.h"
#include "genzi/scene/ray_index.h"

namespace genzi::views {

// The reference rasterises the whole 512 x 512 frame; only pixels whose ray passes through the patch's bounding
// box can show a patch cell, so just that window is ray cast (each pixel centre, nearest hit, depth in [znear,
// zfar] as a rasteriser clips). The result is the same as for the whole frame, at ~1/50 of the rays.
double visibility_ratio(const scene::RayIndex& index, const scene::LocalPatch& patch, const geometry::Camera& camera);

// How far in front of the point a surface may lie at the point's pixel before it counts as hiding it (m): points
// may sit up to 2 cm inside a soft surface, and the pixel centre's ray is up to half a pixel off the point's.
inline constexpr double point_occlusion_tolerance = 0.05;

// Whether the camera sees the point itself: the ray through the centre of the pixel the point projects to (as a
// render shows it) meets nothing more than point_occlusion_tolerance in front of the point. False when the point
// is outside the image or not in front of the camera.
bool sees_point(const scene::RayIndex& index, const geometry::Camera& camera, const Eigen::Vector3d& point);

}  // namespace genzi::views
