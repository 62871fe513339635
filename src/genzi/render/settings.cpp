#include "genzi/render/settings.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::render {
namespace {

std::vector<double> sized(const Config& config, const char* key, std::size_t size) {
  std::vector<double> values = config.numbers(key);
  require(values.size() == size, "config list has the wrong length",
          {.field = key, .value = std::to_string(values.size()) + " numbers", .expected = std::to_string(size) + " numbers"});
  for (double v : values) {
    require(std::isfinite(v), "config list holds a non-finite number", {.field = key, .expected = "finite numbers"});
  }
  return values;
}

Eigen::Vector3f vec3(const std::vector<double>& v) { return {float(v[0]), float(v[1]), float(v[2])}; }

void non_negative(const Eigen::Vector3f& v, const char* key) {
  require((v.array() >= 0.f).all(), "colour components must not be negative", {.field = key, .expected = ">= 0"});
}

}  // namespace

RenderSettings RenderSettings::from_config(const Config& config) {
  RenderSettings s;
  const std::vector<double> bg = sized(config, "render.bg_color", 4);
  s.bg_color = {float(bg[0]), float(bg[1]), float(bg[2]), float(bg[3])};
  require((s.bg_color.array() >= 0.f).all() && (s.bg_color.array() <= 1.f).all(), "background colour out of range",
          {.field = "render.bg_color", .expected = "RGBA components in [0, 1]"});
  s.ambient_light = vec3(sized(config, "render.ambient_light", 3));
  non_negative(s.ambient_light, "render.ambient_light");
  s.dir_light_color = vec3(sized(config, "render.dir_light_color", 3));
  non_negative(s.dir_light_color, "render.dir_light_color");
  s.dir_light_intensity = float(config.number("render.dir_light_intensity"));
  require(s.dir_light_intensity >= 0.f, "light intensity must not be negative",
          {.field = "render.dir_light_intensity", .value = std::to_string(s.dir_light_intensity), .expected = ">= 0"});
  if (const auto position = config.optional_numbers("render.pt_light_position")) {
    require(position->size() == 3, "point light position must be x, y, z",
            {.field = "render.pt_light_position", .value = std::to_string(position->size()) + " numbers", .expected = "3 numbers or null"});
    PointLight light;
    light.position = vec3(*position);
    light.color = vec3(sized(config, "render.pt_light_color", 3));
    non_negative(light.color, "render.pt_light_color");
    light.intensity = float(config.number("render.pt_light_intensity"));
    require(light.intensity >= 0.f, "light intensity must not be negative",
            {.field = "render.pt_light_intensity", .value = std::to_string(light.intensity), .expected = ">= 0"});
    s.point_light = light;
  }
  s.no_lighting = config.flag("render.no_lighting");
  s.cull_faces = config.flag("render.cull_faces");
  s.shadows = config.flag("render.shadows");
  s.human_color = vec3(sized(config, "render.human_color", 3));
  require((s.human_color.array() >= 0.f).all() && (s.human_color.array() <= 1.f).all(), "body colour out of range",
          {.field = "render.human_color", .expected = "RGB components in [0, 1]"});
  s.samples_per_pixel = config.integer("render.samples_per_pixel");
  const int k = int(std::lround(std::sqrt(double(std::max(s.samples_per_pixel, 0)))));
  require(s.samples_per_pixel >= 1 && s.samples_per_pixel <= 256 && k * k == s.samples_per_pixel,
          "samples per pixel must be a perfect square (a k x k grid)",
          {.field = "render.samples_per_pixel", .value = std::to_string(s.samples_per_pixel), .expected = "1, 4, 9, 16, ... 256"});
  return s;
}

RenderSettings untextured_human_settings(const RenderSettings& scene) {
  RenderSettings human = scene;
  human.dir_light_intensity = std::min(5.f, scene.dir_light_intensity);
  return human;
}

}  // namespace genzi::render
