#include "genzi/render/silhouette.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <string>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/render/sampling.h"

namespace genzi::render {

Image8 render_silhouette(const geometry::Camera& camera, const scene::RayIndex& body, const scene::RayIndex* occluders,
                         int samples_per_pixel) {
  const SampleGrid grid(samples_per_pixel);
  const int spp = grid.size();
  const int width = camera.width, height = camera.height;
  Image8 mask(width, height, 1);
  const geometry::PixelRays pixel_rays(camera);
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& rows) {
    const std::size_t count = std::size_t(rows.size()) * width * spp;
    std::vector<scene::Ray> rays(count);
    std::vector<scene::Hit> hits(count);
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < width; ++x) {
        for (int s = 0; s < spp; ++s) {
          const Eigen::Vector2d offset = grid.offset(s);
          const geometry::CameraRay ray = pixel_rays(x + offset.x(), y + offset.y());
          rays[(std::size_t(y - rows.begin()) * width + x) * spp + s] = {
              ray.origin.cast<float>(), ray.direction.cast<float>(), float(camera.znear), float(camera.zfar)};
        }
      }
    }
    body.intersect(rays, hits);
    std::vector<std::uint8_t> hidden(count, 0);
    if (occluders) {
      // A body hit is hidden when the scene has anything strictly in front of it along the same ray.
      std::vector<scene::Ray> probes(rays);
      for (std::size_t r = 0; r < count; ++r) probes[r].tfar = hits[r].hit() ? hits[r].t : probes[r].tnear;
      occluders->occluded(probes, hidden);
    }
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < width; ++x) {
        int covered = 0;
        for (int s = 0; s < spp; ++s) {
          const std::size_t r = (std::size_t(y - rows.begin()) * width + x) * spp + s;
          covered += hits[r].hit() && !hidden[r];
        }
        mask.at(x, y) = 2 * covered >= spp ? 255 : 0;
      }
    }
  });
  return mask;
}

RenderOutput composite(const RenderOutput& scene, const RenderOutput& body) {
  const int width = scene.rgb.width, height = scene.rgb.height;
  require(body.rgb.width == width && body.rgb.height == height && scene.mask.width == width && body.mask.width == width &&
              scene.depth.width == width && body.depth.width == width,
          "scene and body renders differ in size",
          {.field = "composite", .value = std::to_string(body.rgb.width) + "x" + std::to_string(body.rgb.height),
           .expected = std::to_string(width) + "x" + std::to_string(height)});
  RenderOutput out = scene;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool body_set = body.mask.at(x, y) != 0;
      const bool scene_set = scene.mask.at(x, y) != 0;
      if (!body_set || (scene_set && body.depth.at(x, y) > scene.depth.at(x, y))) continue;
      for (int c = 0; c < 3; ++c) out.rgb.at(x, y, c) = body.rgb.at(x, y, c);
      out.mask.at(x, y) = 255;
      out.depth.at(x, y) = body.depth.at(x, y);
    }
  }
  return out;
}

RenderOutput render_with_body(const Renderer& scene, const scene::RayIndex& body, const geometry::Camera& camera,
                              const RenderSettings& scene_settings) {
  const Renderer body_renderer(body, {Appearance::plain(scene_settings.human_color)});
  return composite(scene.render(camera, scene_settings),
                   body_renderer.render(camera, untextured_human_settings(scene_settings)));
}

}  // namespace genzi::render
