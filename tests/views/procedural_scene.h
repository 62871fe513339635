#pragma once
// Procedurally built scenes for the views and render tests and benchmarks: boxes, quads and spheres in the world
// frame (metres, +z up) with plain-colour materials, wrapped as a scene::Scene (identity file-to-world).
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "genzi/scene/mesh.h"

namespace genzi::test {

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
  scene::Scene build(const std::string& name) const;

 private:
  std::uint32_t vertex(const Eigen::Vector3f& p, const Eigen::Vector2f& uv = Eigen::Vector2f::Zero());
  void face(std::uint32_t a, std::uint32_t b, std::uint32_t c, int material);

  scene::TriangleMesh mesh_;
  std::vector<scene::Material> materials_;
  std::vector<scene::Texture> textures_;
};

// A 6 x 5 x 3 m room with a table (top at 0.75 m), a stool (seat at 0.45 m) and a shelf against a wall.
scene::Scene make_room();
inline const Eigen::Vector3d room_stool_seat{1.0, -0.8, 0.45};  // on the stool's seat, the interaction point

// A room filled with spheres, about `triangles` faces in all (for the speed benchmarks).
scene::Scene make_dense_room(std::size_t triangles);

}  // namespace genzi::test
