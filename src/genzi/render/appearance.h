#pragma once
// How the geometry in a RayIndex looks: per-face materials with optional textures (a scene), or one plain colour
// (the body). Colours are linear except textures, which are sRGB-encoded as stored.
#include <Eigen/Core>
#include <vector>

#include "genzi/scene/mesh.h"

namespace genzi::render {

struct Appearance {
  const std::vector<scene::Material>* materials = nullptr;  // by TriangleMesh::face_material; not owned
  const std::vector<scene::Texture>* textures = nullptr;    // not owned
  Eigen::Vector4f plain_color{0.5f, 0.5f, 0.5f, 1.f};       // faces without a (valid) material

  static Appearance of_scene(const scene::Scene& scene);  // the scene must outlive the appearance
  static Appearance plain(const Eigen::Vector3f& color);
};

// Bilinear lookup with repeat wrapping; uv has v pointing down the image (glTF). `decode` converts the texels to
// linear before interpolating; otherwise the stored values (/255) are interpolated. Missing channels: grey images
// give RGB = grey, alpha defaults to 1.
Eigen::Vector4f sample_texture(const Image8& texture, const Eigen::Vector2f& uv, bool decode);

}  // namespace genzi::render
