#pragma once
// The one pinhole camera of genzi, shared by the renderer, the projector and the exporters. OpenGL style as in
// the reference (pyrender): the camera looks along its local -z axis, local +y is image up; images have their
// origin at the top-left corner with y pointing down, and pixel coordinates are continuous in [0, W] x [0, H].
#include <Eigen/Core>

namespace genzi::geometry {

// A ray in world coordinates. `direction` is scaled so that its camera-space z component is -1: the ray
// parameter t is then the depth along the camera's -z axis, and [znear, zfar] clips exactly like a rasteriser.
struct CameraRay {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
};

struct Camera {
  Eigen::Vector3d eye{0, 0, 0};
  Eigen::Vector3d look_at{0, 0, -1};
  Eigen::Vector3d up{0, 0, 1};
  double fov_deg = 60.0;  // vertical field of view
  int width = 512;
  int height = 512;
  double znear = 0.1;
  double zfar = 20.0;

  // V = R * T (reference spec 2.4): R has rows x_c, y_c, z_c with z_c = normalise(eye - look_at),
  // x_c = normalise(up x z_c), y_c = z_c x x_c; T translates by -eye.
  Eigen::Matrix4d world_to_camera() const;
  Eigen::Matrix4d camera_to_world() const;  // the camera pose, V^-1
  // pyrender's PerspectiveCamera matrix (aspect = width / height).
  Eigen::Matrix4d projection() const;
  // Pixel intrinsics for the y-down, z-forward (OpenCV) frame, i.e. camera coordinates (x, -y, -z):
  // fx = fy = (H/2) / tan(fov/2), cx = W/2, cy = H/2. K * (x, -y, -z) / (-z) equals project().
  Eigen::Matrix3d intrinsics() const;

  // Pixel (u, v) of a world point: clip = P V [X, 1], ndc = clip.xyz / clip.w, u = (ndc.x + 1)/2 W,
  // v = H - (ndc.y + 1)/2 H. No special handling for points behind the camera (as in the reference).
  Eigen::Vector2d project(const Eigen::Vector3d& world_point) const;
  // Depth of a world point along the camera's -z axis (positive in front of the camera).
  double depth(const Eigen::Vector3d& world_point) const;
  // The ray through continuous pixel position (px, py): the inverse of project(). Pixel (i, j)'s centre is
  // (i + 0.5, j + 0.5).
  CameraRay pixel_ray(double px, double py) const;
};

// pixel_ray() for many pixels of one camera: the basis is computed once (renderers cast ~1 M rays per view).
class PixelRays {
 public:
  explicit PixelRays(const Camera& camera);
  CameraRay operator()(double px, double py) const {
    const Eigen::Vector3d in_camera((2.0 * px * inv_width_ - 1.0) * half_width_, (1.0 - 2.0 * py * inv_height_) * half_height_, -1.0);
    return {eye_, rotation_ * in_camera};
  }

 private:
  Eigen::Vector3d eye_;
  Eigen::Matrix3d rotation_;  // camera -> world
  double inv_width_, inv_height_;
  double half_width_, half_height_;  // of the image plane at depth 1
};

// Normalises v, clamping the norm to at least 1e-6 like the reference, so degenerate input never divides by 0.
Eigen::Vector3d normalise_clamped(const Eigen::Vector3d& v);

}  // namespace genzi::geometry
