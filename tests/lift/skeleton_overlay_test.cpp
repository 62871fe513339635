#include "genzi/lift/skeleton_overlay.h"

#include <gtest/gtest.h>

#include <vector>

#include "test_errors.h"

namespace genzi::lift {
namespace {

// A camera 2 m in front of the origin along -y, looking at it, z up.
geometry::Camera front_camera(int size) {
  geometry::Camera c;
  c.eye = {0, -2, 0};
  c.look_at = {0, 0, 0};
  c.up = {0, 0, 1};
  c.width = c.height = size;
  return c;
}

bool differs(const Image8& a, const Image8& b, int x, int y) {
  for (int c = 0; c < 3; ++c)
    if (a.at(x, y, c) != b.at(x, y, c)) return true;
  return false;
}

TEST(SkeletonOverlay, DrawsBonesTargetsAndNothingBehindTheCamera) {
  const int size = 128;
  OverlayView view{.view = 3, .camera = front_camera(size)};
  // A vertical bone through the image centre, a second one to a joint behind the camera.
  const std::vector<Eigen::Vector3d> joints = {{0, 0, -0.4}, {0, 0, 0.4}, {0.5, -3, 0.0}};
  const std::vector<int64_t> parents = {-1, 0, 0};
  ViewTargets targets;
  targets.score.fill(0.0);
  targets.xy[5] = Eigen::Vector2d(96.0, 96.0) / size;  // one detected target, drawn as a green ring
  targets.score[5] = 1.0;
  targets.xy[6] = Eigen::Vector2d(32.0, 96.0) / size;  // score 0: not drawn
  view.targets = &targets;
  view.target_scale = size;

  const Image8 blank(size, size, 3, 0);
  Image8 image = blank;
  draw_skeleton_overlay(image, view, joints, parents);

  const Eigen::Vector2d top = view.camera.project(joints[1]);
  EXPECT_TRUE(differs(image, blank, int(top.x()), int(0.5 * (top.y() + 64))));  // on the bone
  const int ring = int(96 + std::max(1.0, size / 100.0));  // the ring's radius, right of its centre
  EXPECT_TRUE(differs(image, blank, ring, 96));
  EXPECT_GT(image.at(ring, 96, 1), image.at(ring, 96, 0));  // green, not red
  EXPECT_FALSE(differs(image, blank, 32 + 1, 96));          // the score-0 target
  // Joint 2 is behind the camera and projects (mirrored) to about (9, 64): its bone from joint 0 at about
  // (64, 86) would cross (36, 75).
  EXPECT_FALSE(differs(image, blank, 36, 75));
}

TEST(SkeletonOverlay, RejectsAnImageOfAnotherSize) {
  const OverlayView view{.view = 0, .camera = front_camera(64)};
  Image8 image(32, 32, 3);
  const std::vector<Eigen::Vector3d> joints = {{0, 0, 0}};
  const std::vector<int64_t> parents = {-1};
  test::expect_error([&] { draw_skeleton_overlay(image, view, joints, parents); }, {"camera's size", "64x64x3"});
}

TEST(SkeletonOverlay, FileNames) { EXPECT_EQ(overlay_file_name(7), "overlay_view007.png"); }

}  // namespace
}  // namespace genzi::lift
