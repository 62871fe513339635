#include "genzi/views/options.h"

#include <string>

#include "genzi/core/error.h"

namespace genzi::views {
namespace {

void check(bool ok, const char* key, double value, const std::string& expected) {
  require(ok, "config value out of range", {.field = key, .value = std::to_string(value), .expected = expected});
}

}  // namespace

ViewOptions ViewOptions::from_config(const Config& config) {
  ViewOptions o;
  o.num_candidates = config.integer("views.num_candidates");
  o.max_views = config.integer("views.max_views");
  o.distance = config.number("views.distance");
  o.fov_deg = config.number("views.fov_deg");
  o.patch_radius = config.number("views.patch_radius");
  o.use_at_normal = config.flag("views.use_at_normal");
  o.normal_cone_deg = config.number("views.normal_cone_deg");
  o.min_elevation_deg = config.number("views.min_elevation_deg");
  o.max_elevation_deg = config.number("views.max_elevation_deg");
  o.min_ratio = config.number("views.min_ratio");
  o.min_views = config.integer("views.min_views");
  o.require_point_visible = config.flag("views.require_point_visible");
  o.znear = config.number("views.znear");
  o.zfar = config.number("views.zfar");
  o.image_size = config.integer("render.image_size");
  o.sign = scene::parse_sign_method(config.text("sdf.sign"));
  o.sign_reach = config.number("sdf.sign_reach");

  check(o.num_candidates >= 2, "views.num_candidates", o.num_candidates, ">= 2");
  check(o.max_views >= 1, "views.max_views", o.max_views, ">= 1");
  check(o.distance > 0, "views.distance", o.distance, "> 0");
  check(o.fov_deg > 0 && o.fov_deg < 180, "views.fov_deg", o.fov_deg, "in (0, 180)");
  check(o.patch_radius > 0, "views.patch_radius", o.patch_radius, "> 0");
  check(o.normal_cone_deg > 0 && o.normal_cone_deg <= 180, "views.normal_cone_deg", o.normal_cone_deg, "in (0, 180]");
  check(o.min_elevation_deg >= -90 && o.min_elevation_deg < o.max_elevation_deg, "views.min_elevation_deg",
        o.min_elevation_deg, ">= -90 and below views.max_elevation_deg");
  check(o.max_elevation_deg <= 90, "views.max_elevation_deg", o.max_elevation_deg, "<= 90");
  check(o.min_ratio >= 0 && o.min_ratio < 1, "views.min_ratio", o.min_ratio, "in [0, 1)");
  check(o.min_views >= 1 && o.min_views <= o.max_views, "views.min_views", o.min_views, "in [1, views.max_views]");
  check(o.znear > 0, "views.znear", o.znear, "> 0");
  check(o.sign_reach > 0, "sdf.sign_reach", o.sign_reach, "> 0");
  check(o.zfar > o.znear, "views.zfar", o.zfar, "> views.znear");
  check(o.distance > o.znear && o.distance < o.zfar, "views.distance", o.distance, "between views.znear and views.zfar");
  check(o.image_size >= 8 && o.image_size <= 8192, "render.image_size", o.image_size, "in [8, 8192]");
  return o;
}

geometry::Camera ViewOptions::camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) const {
  geometry::Camera camera;
  camera.eye = eye;
  camera.look_at = target;
  camera.up = up;
  camera.fov_deg = fov_deg;
  camera.width = image_size;
  camera.height = image_size;
  camera.znear = znear;
  camera.zfar = zfar;
  return camera;
}

}  // namespace genzi::views
