#include "genzi/geometry/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace genzi::geometry {

Eigen::Vector3d normalise_clamped(const Eigen::Vector3d& v) { return v / std::max(v.norm(), 1e-6); }

namespace {

double tan_half_fov(const Camera& camera) { return std::tan(camera.fov_deg * std::numbers::pi / 360.0); }

Eigen::Matrix3d camera_rotation(const Camera& camera) {
  const Eigen::Vector3d z = normalise_clamped(camera.eye - camera.look_at);
  const Eigen::Vector3d x = normalise_clamped(camera.up.cross(z));
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  return r;
}

}  // namespace

Eigen::Matrix4d Camera::world_to_camera() const {
  const Eigen::Matrix3d r = camera_rotation(*this);
  Eigen::Matrix4d v = Eigen::Matrix4d::Identity();
  v.topLeftCorner<3, 3>() = r;
  v.topRightCorner<3, 1>() = -r * eye;  // R * T with T = translate(-eye)
  return v;
}

Eigen::Matrix4d Camera::camera_to_world() const {
  const Eigen::Matrix3d r = camera_rotation(*this);
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topLeftCorner<3, 3>() = r.transpose();
  pose.topRightCorner<3, 1>() = eye;
  return pose;
}

Eigen::Matrix4d Camera::projection() const {
  const double t = tan_half_fov(*this);
  const double a = double(width) / double(height);
  const double n = znear, f = zfar;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 1.0 / (a * t);
  p(1, 1) = 1.0 / t;
  p(2, 2) = (f + n) / (n - f);
  p(2, 3) = 2.0 * f * n / (n - f);
  p(3, 2) = -1.0;
  return p;
}

Eigen::Matrix3d Camera::intrinsics() const {
  const double focal = 0.5 * height / tan_half_fov(*this);
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = focal;
  k(1, 1) = focal;
  k(0, 2) = 0.5 * width;
  k(1, 2) = 0.5 * height;
  return k;
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world_point) const {
  const Eigen::Vector4d clip = projection() * world_to_camera() * world_point.homogeneous();
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return {(ndc.x() + 1.0) / 2.0 * width, height - (ndc.y() + 1.0) / 2.0 * height};
}

double Camera::depth(const Eigen::Vector3d& world_point) const {
  return -(world_to_camera() * world_point.homogeneous()).z();
}

CameraRay Camera::pixel_ray(double px, double py) const { return PixelRays(*this)(px, py); }

PixelRays::PixelRays(const Camera& camera)
    : eye_(camera.eye),
      rotation_(camera_rotation(camera).transpose()),
      inv_width_(1.0 / camera.width),
      inv_height_(1.0 / camera.height),
      half_width_(tan_half_fov(camera) * camera.width / camera.height),
      half_height_(tan_half_fov(camera)) {}

}  // namespace genzi::geometry
