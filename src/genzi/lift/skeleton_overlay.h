#pragma once
// Overlays of a fitted skeleton on the views it was fitted to, for checking a fit by eye: the scene render
// (with the body composited in, when given) under the 55-joint kinematic tree projected into the view, the
// view's 17 fitting targets as small circles coloured from red (score 0) to green (score >= 1), and the view's
// weight as text. A lighter stand-in for the reference's pose2d{v}_optim.png (spec §1.4): genzi draws the
// bones as anti-aliased 2D lines instead of rendering cylinder meshes.
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/geometry/camera.h"
#include "genzi/lift/keypoints.h"
#include "genzi/render/renderer.h"
#include "genzi/render/settings.h"
#include "genzi/scene/ray_index.h"

namespace genzi::lift {

struct OverlayView {
  int view = 0;  // id in views.json, for the file name
  geometry::Camera camera;
  const ViewTargets* targets = nullptr;  // the fit's targets for this view (pixels / target_scale), or none
  double target_scale = 512;             // what the targets' pixels were divided by
  double weight = 1;                     // the view's final weight
};

// Draws the skeleton (joints[i] is joint i, world frame; parents[i] < 0 for the root), the targets and the
// weight label onto an RGB image of the camera's size. Bones with an end behind the camera are left out.
void draw_skeleton_overlay(Image8& image, const OverlayView& view, std::span<const Eigen::Vector3d> joints,
                           std::span<const int64_t> parents);

// "overlay_view007.png" for view 7.
std::string overlay_file_name(int view);

// Renders every view (the scene through `scene`, with `body` composited in unless it is null), draws the
// overlay and writes dir/overlay_view{NNN}.png. Returns the paths written.
std::vector<std::filesystem::path> write_skeleton_overlays(const std::filesystem::path& dir, const render::Renderer& scene,
                                                           const scene::RayIndex* body,
                                                           const render::RenderSettings& settings,
                                                           std::span<const OverlayView> views,
                                                           std::span<const Eigen::Vector3d> joints,
                                                           std::span<const int64_t> parents);

}  // namespace genzi::lift
