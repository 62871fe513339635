#pragma once
// Builds a scene::Scene from primitives: boxes, quads and spheres in the world frame (metres, +z up) with
// plain-colour or textured materials, identity file-to-world. Used by the built-in room, tests and benchmarks.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/scene/mesh.h"

namespace genzi::scene {

class SceneBuilder {
 public:
  // A material of one linear colour; returns its index.
  int material(const Eigen::Vector3f& color, int texture = -1);
  int texture(Image8 image, const std::string& name);

  void triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, int material);
  // An axis-aligned box with outward faces (12 triangles; vertices not shared between faces).
  void box(const Eigen::Vector3f& min, const Eigen::Vector3f& max, int material);
  // A quad a, b, c, d (counter-clockwise seen from the side its normal points to), optionally with UVs per corner.
  void quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, const Eigen::Vector3f& d,
            int material, const Eigen::Vector2f* uvs = nullptr);
  // A UV sphere (2 * rings * segments triangles, minus the pole slivers' duplicates) with outward faces.
  void sphere(const Eigen::Vector3f& center, float radius, int rings, int segments, int material);
  // A room's shell seen from inside: floor z = 0, ceiling z = height, four walls, all facing inwards; every
  // surface is one quad (two big triangles).
  void room(const Eigen::Vector3f& min, const Eigen::Vector3f& max, int floor_material, int wall_material);

  std::size_t num_faces() const { return mesh_.faces.size(); }
  Scene build(const std::string& name) const;

 private:
  std::uint32_t vertex(const Eigen::Vector3f& p, const Eigen::Vector2f& uv = Eigen::Vector2f::Zero());
  void face(std::uint32_t a, std::uint32_t b, std::uint32_t c, int material);

  TriangleMesh mesh_;
  std::vector<Material> materials_;
  std::vector<Texture> textures_;
};

}  // namespace genzi::scene
