#pragma once
// A ray-cast renderer on the scene's RayIndex: lit (or flat) RGB, a coverage mask and depth, like the reference's
// pyrender renders (spec 3.1-3.2).
//
// Shading is Lambertian, close to pyrender's default metallic-roughness material without its small specular
// lobe: radiance = albedo / pi * sum over lights of (colour * intensity * max(0, n . l)) + albedo * ambient, where
// albedo = material base colour * decoded texture * vertex colour. The directional light is a headlight along the
// view direction; the point light falls off as 1 / distance^2, as in pyrender. Shading normals are the mesh's
// vertex normals (interpolated) when it has them, else the face normal, and are turned to face the camera, so
// both sides of a face are lit (pyrender leaves back faces dark; we draw them lit unless cull_faces drops them).
// Shadows, when on, come from occlusion rays towards the point light; the headlight casts none (seen from the
// camera it lights exactly what the camera sees; as a light at infinity it would black out enclosed rooms, whose
// walls block its parallel rays). The output encoding is pyrender's: display = linear^(1/2.2), and 8-bit values
// are display * 255 truncated. Flat shading (no_lighting) shows the
// stored colours (base colour * raw texture * vertex colour) with no decoding, as pyrender's flat shader does.
//
// Each pixel takes a k x k stratified grid of samples; colours are averaged in display space (like an MSAA
// resolve of pyrender's gamma-encoded output), coverage is the fraction of samples that hit, the mask is
// coverage >= 0.5, and depth is the nearest hit's depth along the camera's -z axis (0 where the mask is unset).
#include <vector>

#include "genzi/core/image.h"
#include "genzi/geometry/camera.h"
#include "genzi/render/appearance.h"
#include "genzi/render/settings.h"
#include "genzi/scene/ray_index.h"

namespace genzi::render {

struct RenderOutput {
  Image8 rgb;    // 3 channels
  Image8 mask;   // 1 channel: 255 where coverage >= 0.5, else 0
  ImageF depth;  // 1 channel: metres along the camera's -z axis; 0 where the mask is unset
};

class Renderer {
 public:
  // One appearance per geometry of `index`; both must outlive the renderer.
  Renderer(const scene::RayIndex& index, std::vector<Appearance> appearances);

  RenderOutput render(const geometry::Camera& camera, const RenderSettings& settings) const;

 private:
  const scene::RayIndex& index_;
  std::vector<Appearance> appearances_;
  std::vector<const scene::TriangleMesh*> meshes_;  // by geometry id, looked up once
};

}  // namespace genzi::render
