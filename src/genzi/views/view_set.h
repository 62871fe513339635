#pragma once
// The cameras chosen around one interaction point: what `genzi views` writes to views.json and every later
// stage (inpainting, 2D pose, lifting, export) reads.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "genzi/geometry/camera.h"

namespace genzi::views {

struct View {
  int id = 0;  // rank order: view_000 is the most visible
  geometry::Camera camera;
  // Fraction of the local patch's area that this camera sees (spec 2.3); absent for user-given eyes when the
  // point has no surface patch.
  std::optional<double> visibility_ratio;
};

struct ViewSet {
  Eigen::Matrix4d file_to_world = Eigen::Matrix4d::Identity();
  Eigen::Vector3d point_file{0, 0, 0};   // the interaction point in the scene file's coordinates and units
  Eigen::Vector3d point_world{0, 0, 0};  // the same point in the world frame (metres, +z up)
  std::vector<View> views;
};

}  // namespace genzi::views
