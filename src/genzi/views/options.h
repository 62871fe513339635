#pragma once
// The knobs of viewpoint selection (config section `views`, plus render.image_size for the visibility render).
#include <Eigen/Core>

#include "genzi/core/config.h"
#include "genzi/geometry/camera.h"
#include "genzi/scene/sdf_build.h"

namespace genzi::views {

struct ViewOptions {
  int num_candidates = 256;  // Fibonacci-sphere directions
  int max_views = 16;
  double distance = 2.0;  // m from the point to each eye
  double fov_deg = 60.0;
  double patch_radius = 0.15;  // m
  bool use_at_normal = true;
  double normal_cone_deg = 135.0;  // directions must be closer than this to the patch normal
  double min_elevation_deg = 0.0;  // directions strictly between these elevations above the horizontal plane
  double max_elevation_deg = 30.0;
  double min_ratio = 0.4;  // a kept view's visibility ratio must exceed this
  int min_views = 1;       // fewer kept views than this is an error
  // genzi's addition to the reference rule: a kept view must also see the point itself. The ratio measures the
  // whole patch, so the reference can keep a view in which, say, an armrest hides the point while most of the
  // seat shows; later stages inpaint and fit at the point, so such views are dropped (config
  // views.require_point_visible when the key exists).
  bool require_point_visible = true;
  double znear = 0.1;
  double zfar = 20.0;
  int image_size = 512;  // square views, as in the reference
  Eigen::Vector3d up{0, 0, 1};  // the world's up axis: the elevation band and every camera's up vector
  // The buried-point check decides inside/outside as the SDF's sign does (sdf.sign, sdf.sign_reach); with
  // SignMethod::none it is skipped.
  scene::SignMethod sign = scene::SignMethod::rays;
  double sign_reach = scene::default_sign_reach;

  // Reads views.*, render.image_size, sdf.sign and sdf.sign_reach; throws genzi::Error naming the key for values out of range.
  static ViewOptions from_config(const Config& config);

  // The camera at `eye` looking at `target` with these options.
  geometry::Camera camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) const;
};

}  // namespace genzi::views
