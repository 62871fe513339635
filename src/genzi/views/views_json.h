#pragma once
// views.json: the chosen cameras, for every later stage and for users.
//
// {
//   "file_to_world": 4x4 (rows), "point_file": [x, y, z], "point_world": [x, y, z],
//   "views": [{"id", "eye", "look_at", "up", "fov_deg", "width", "height", "znear", "zfar",
//              "intrinsics": 3x3 pixel K (y down, see geometry::Camera::intrinsics),
//              "world_to_camera": 4x4 OpenGL view matrix, "visibility_ratio": number or null}, ...]
// }
// The camera is defined by eye, look_at, up, fov_deg, size and clip planes; intrinsics and world_to_camera are
// written for consumers and checked on read, so a hand-edited file cannot disagree with itself.
//
// Eyes file (`genzi views --eyes`): {"eyes": [[x, y, z], ...], "frame": "file" | "world"}; "file" (the default)
// means the scene file's own coordinates and units, like --at.
#include <filesystem>
#include <vector>

#include "genzi/scene/mesh.h"
#include "genzi/views/view_set.h"

namespace genzi::views {

void write_views_json(const std::filesystem::path& path, const ViewSet& views);  // atomic
ViewSet read_views_json(const std::filesystem::path& path);

// The eyes in the world frame.
std::vector<Eigen::Vector3d> read_eyes_json(const std::filesystem::path& path, const scene::Normalization& normalization);

}  // namespace genzi::views
