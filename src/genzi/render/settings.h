#pragma once
// Render controls (config section `render`, the reference's per-scene render args of spec 3.1).
#include <Eigen/Core>
#include <optional>

#include "genzi/core/config.h"

namespace genzi::render {

struct PointLight {
  Eigen::Vector3f position{0.f, 0.f, 20.f};  // world, m; fixed in the world
  Eigen::Vector3f color{1.f, 1.f, 1.f};
  float intensity = 5.f;  // candela-like: radiance = color * intensity / distance^2
};

struct RenderSettings {
  Eigen::Vector4f bg_color{0.5f, 0.5f, 0.5f, 0.f};  // display RGB, and alpha (0 keeps the mask meaningful)
  Eigen::Vector3f ambient_light{0.f, 0.f, 0.f};     // linear RGB
  // The directional light is a headlight: it shines along the camera's view direction.
  Eigen::Vector3f dir_light_color{1.f, 1.f, 1.f};
  float dir_light_intensity = 5.f;
  std::optional<PointLight> point_light;
  bool no_lighting = false;  // flat: the base colour as stored, no lights
  bool cull_faces = false;   // skip back faces (by winding); otherwise both sides are drawn
  bool shadows = false;      // occlusion rays towards the point light (the headlight casts none)
  int samples_per_pixel = 4; // a perfect square: a k x k stratified grid in each pixel
  Eigen::Vector3f human_color{0.5f, 0.5f, 0.5f};  // linear albedo of the untextured body in composites

  // Reads render.*; throws genzi::Error naming the key for values out of range.
  static RenderSettings from_config(const Config& config);
};

// The reference's human render args (spec 3.3, Sketchfab, untextured human): the scene's, with the directional
// light capped at intensity 5.
RenderSettings untextured_human_settings(const RenderSettings& scene);

}  // namespace genzi::render
