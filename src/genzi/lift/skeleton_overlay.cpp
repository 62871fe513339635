#include "genzi/lift/skeleton_overlay.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "genzi/core/error.h"
#include "genzi/core/progress.h"
#include "genzi/render/silhouette.h"

namespace genzi::lift {
namespace {

// The image buffer seen as an OpenCV matrix (no copy); colours below are in its RGB order.
cv::Mat as_mat(Image8& image) { return cv::Mat(image.height, image.width, CV_8UC3, image.data.data()); }

cv::Point2d pixel(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

// Line widths and radii grow with the image so 256 and 1024 px overlays read alike.
int stroke(const Image8& image, double fraction) { return std::max(1, int(std::lround(fraction * std::min(image.width, image.height)))); }

cv::Scalar score_color(double score) {
  const double s = std::clamp(score, 0.0, 1.0);
  return {255.0 * (1.0 - s), 255.0 * s, 0.0};
}

void draw_bones(cv::Mat& mat, const Image8& image, const geometry::Camera& camera, std::span<const Eigen::Vector3d> joints,
                std::span<const int64_t> parents) {
  const cv::Scalar bone_color(240, 240, 240);
  const cv::Scalar joint_color(30, 120, 255);
  const int width = stroke(image, 1.0 / 170);
  std::vector<bool> visible(joints.size());
  std::vector<Eigen::Vector2d> projected(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    visible[j] = camera.depth(joints[j]) > camera.znear;
    projected[j] = camera.project(joints[j]);
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const int64_t parent = parents[j];
    if (parent < 0 || !visible[j] || !visible[std::size_t(parent)]) continue;
    cv::line(mat, pixel(projected[std::size_t(parent)]), pixel(projected[j]), bone_color, width, cv::LINE_AA);
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (visible[j]) cv::circle(mat, pixel(projected[j]), width, joint_color, cv::FILLED, cv::LINE_AA);
  }
}

void draw_targets(cv::Mat& mat, const Image8& image, const ViewTargets& targets, double scale) {
  const int radius = stroke(image, 1.0 / 100);
  for (std::size_t i = 0; i < targets.xy.size(); ++i) {
    if (!(targets.score[i] > 0)) continue;  // a point the detection or layout lacks
    cv::circle(mat, pixel(targets.xy[i] * scale), radius, score_color(targets.score[i]), std::max(1, radius / 3), cv::LINE_AA);
  }
}

void draw_label(cv::Mat& mat, const Image8& image, const OverlayView& view) {
  char text[64];
  std::snprintf(text, sizeof text, "view %03d  w = %.3f", view.view, view.weight);
  const double scale = std::max(0.3, image.height / 900.0);
  const cv::Point origin(stroke(image, 0.02), stroke(image, 0.05));
  cv::putText(mat, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(mat, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

void draw_skeleton_overlay(Image8& image, const OverlayView& view, std::span<const Eigen::Vector3d> joints,
                           std::span<const int64_t> parents) {
  require(image.channels == 3 && image.width == view.camera.width && image.height == view.camera.height,
          "the overlay needs an RGB image of the camera's size",
          {.field = "view " + std::to_string(view.view),
           .value = std::to_string(image.width) + "x" + std::to_string(image.height) + "x" + std::to_string(image.channels),
           .expected = std::to_string(view.camera.width) + "x" + std::to_string(view.camera.height) + "x3"});
  require(joints.size() == parents.size(), "one parent per joint is needed",
          {.field = "parents", .value = std::to_string(parents.size()), .expected = std::to_string(joints.size())});
  cv::Mat mat = as_mat(image);
  draw_bones(mat, image, view.camera, joints, parents);
  if (view.targets) draw_targets(mat, image, *view.targets, view.target_scale);
  draw_label(mat, image, view);
}

std::string overlay_file_name(int view) {
  char name[48];
  std::snprintf(name, sizeof name, "overlay_view%03d.png", view);
  return name;
}

std::vector<std::filesystem::path> write_skeleton_overlays(const std::filesystem::path& dir, const render::Renderer& scene,
                                                           const scene::RayIndex* body,
                                                           const render::RenderSettings& settings,
                                                           std::span<const OverlayView> views,
                                                           std::span<const Eigen::Vector3d> joints,
                                                           std::span<const int64_t> parents) {
  std::vector<std::filesystem::path> written;
  Progress progress("drawing skeleton overlays", std::int64_t(views.size()));
  for (const OverlayView& view : views) {
    render::RenderOutput frame =
        body ? render::render_with_body(scene, *body, view.camera, settings) : scene.render(view.camera, settings);
    draw_skeleton_overlay(frame.rgb, view, joints, parents);
    written.push_back(dir / overlay_file_name(view.view));
    write_image(written.back(), frame.rgb);
    progress.advance();
  }
  return written;
}

}  // namespace genzi::lift
