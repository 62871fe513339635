#include "genzi/views/visibility.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace genzi::views {
namespace {

struct PixelWindow {
  int x0, y0, x1, y1;  // half-open
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

// Pixels whose centre rays may meet the box: its corners' projections, widened by a pixel. The whole frame when a
// corner is not in front of the camera (the projection of such a point says nothing about where the box is).
PixelWindow window_of(const Eigen::AlignedBox3f& box, const geometry::Camera& camera) {
  const PixelWindow frame{0, 0, camera.width, camera.height};
  double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner = box.corner(Eigen::AlignedBox3f::CornerType(k)).cast<double>();
    if (!(camera.depth(corner) > 1e-9)) return frame;
    const Eigen::Vector2d uv = camera.project(corner);
    u0 = std::min(u0, uv.x()), u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y()), v1 = std::max(v1, uv.y());
  }
  auto clamp_x = [&](double x) { return int(std::clamp(x, 0.0, double(camera.width))); };
  auto clamp_y = [&](double y) { return int(std::clamp(y, 0.0, double(camera.height))); };
  return {clamp_x(std::floor(u0) - 1), clamp_y(std::floor(v0) - 1), clamp_x(std::ceil(u1) + 1), clamp_y(std::ceil(v1) + 1)};
}

}  // namespace

double visibility_ratio(const scene::RayIndex& index, const scene::LocalPatch& patch, const geometry::Camera& camera) {
  if (patch.cells().empty() || !(patch.area() > 0.0)) return 0.0;
  const PixelWindow window = window_of(patch.bounds(), camera);
  if (window.width() <= 0 || window.height() <= 0) return 0.0;

  const geometry::PixelRays pixel_rays(camera);
  std::vector<scene::Ray> rays(std::size_t(window.width()) * window.height());
  for (int y = window.y0; y < window.y1; ++y) {
    for (int x = window.x0; x < window.x1; ++x) {
      const geometry::CameraRay ray = pixel_rays(x + 0.5, y + 0.5);
      rays[std::size_t(y - window.y0) * window.width() + (x - window.x0)] = {
          ray.origin.cast<float>(), ray.direction.cast<float>(), float(camera.znear), float(camera.zfar)};
    }
  }
  std::vector<scene::Hit> hits(rays.size());
  index.intersect(rays, hits);

  std::vector<char> covered(patch.cells().size(), 0);
  for (const scene::Hit& hit : hits) {
    if (!hit.hit() || hit.geometry != 0) continue;
    const int cell = patch.find(hit.face, hit.u, hit.v);
    if (cell >= 0) covered[cell] = 1;
  }
  double kept = 0.0;
  for (std::size_t c = 0; c < covered.size(); ++c) {
    const scene::PatchCell& cell = patch.cells()[c];
    const Eigen::Vector3d to_eye = camera.eye - cell.centroid().cast<double>();
    if (covered[c] && to_eye.dot(cell.normal.cast<double>()) > 0.0) kept += cell.area;
  }
  return kept / patch.area();
}

bool sees_point(const scene::RayIndex& index, const geometry::Camera& camera, const Eigen::Vector3d& point) {
  const double depth = camera.depth(point);
  if (!(depth > camera.znear && depth < camera.zfar)) return false;
  const Eigen::Vector2d uv = camera.project(point);
  if (!(uv.x() >= 0 && uv.x() < camera.width && uv.y() >= 0 && uv.y() < camera.height)) return false;
  const geometry::CameraRay ray = camera.pixel_ray(std::floor(uv.x()) + 0.5, std::floor(uv.y()) + 0.5);
  const scene::Hit hit = index.intersect({ray.origin.cast<float>(), ray.direction.cast<float>(), float(camera.znear),
                                          float(depth - point_occlusion_tolerance)});
  return !hit.hit();
}

}  // namespace genzi::views
