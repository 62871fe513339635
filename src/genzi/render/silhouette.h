#pragma once
// Silhouette masks of an extra mesh (the body) and the scene + body composite of spec 3.4.
#include "genzi/core/image.h"
#include "genzi/geometry/camera.h"
#include "genzi/render/renderer.h"
#include "genzi/scene/ray_index.h"

namespace genzi::render {

// 255 where at least half of a pixel's samples hit `body` (and, with `occluders`, are not hidden behind them:
// nothing of the occluders lies between the camera and the body hit), else 0. One channel.
Image8 render_silhouette(const geometry::Camera& camera, const scene::RayIndex& body, const scene::RayIndex* occluders,
                         int samples_per_pixel);

// Per pixel: the body's pixel where its mask is set and either the scene's mask is unset or the body is not
// behind the scene (body depth <= scene depth); the scene's pixel otherwise. The mask is the union; the depth
// follows the chosen pixel.
RenderOutput composite(const RenderOutput& scene, const RenderOutput& body);

// The scene render of `scene_settings` with the body (geometry 0 of `body`) composited in: the body in the plain
// colour scene_settings.human_color, lit with the untextured-human settings (spec 3.3, 3.4).
RenderOutput render_with_body(const Renderer& scene, const scene::RayIndex& body, const geometry::Camera& camera,
                              const RenderSettings& scene_settings);

}  // namespace genzi::render
