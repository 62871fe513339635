#include "genzi/scene/scene_builder.h"

#include <cmath>
#include <numbers>

namespace genzi::scene {

int SceneBuilder::material(const Eigen::Vector3f& color, int texture) {
  Material m;
  m.name = "material" + std::to_string(materials_.size());
  m.base_color = {color.x(), color.y(), color.z(), 1.f};
  m.base_color_texture = texture;
  materials_.push_back(m);
  return int(materials_.size()) - 1;
}

int SceneBuilder::texture(Image8 image, const std::string& name) {
  textures_.push_back({name, std::move(image)});
  return int(textures_.size()) - 1;
}

std::uint32_t SceneBuilder::vertex(const Eigen::Vector3f& p, const Eigen::Vector2f& uv) {
  mesh_.positions.push_back(p);
  mesh_.uvs.push_back(uv);
  return std::uint32_t(mesh_.positions.size() - 1);
}

void SceneBuilder::face(std::uint32_t a, std::uint32_t b, std::uint32_t c, int material) {
  mesh_.faces.push_back({a, b, c});
  mesh_.face_material.push_back(material);
}

void SceneBuilder::triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, int material) {
  face(vertex(a), vertex(b), vertex(c), material);
}

void SceneBuilder::quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                        const Eigen::Vector3f& d, int material, const Eigen::Vector2f* uvs) {
  const Eigen::Vector2f zero = Eigen::Vector2f::Zero();
  const std::uint32_t ia = vertex(a, uvs ? uvs[0] : zero), ib = vertex(b, uvs ? uvs[1] : zero);
  const std::uint32_t ic = vertex(c, uvs ? uvs[2] : zero), id = vertex(d, uvs ? uvs[3] : zero);
  face(ia, ib, ic, material);
  face(ia, ic, id, material);
}

void SceneBuilder::box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int material) {
  auto p = [&](int x, int y, int z) { return Eigen::Vector3f(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z()); };
  quad(p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0), material);  // -z
  quad(p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1), material);  // +z
  quad(p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1), material);  // -y
  quad(p(0, 1, 0), p(0, 1, 1), p(1, 1, 1), p(1, 1, 0), material);  // +y
  quad(p(0, 0, 0), p(0, 0, 1), p(0, 1, 1), p(0, 1, 0), material);  // -x
  quad(p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1), material);  // +x
}

void SceneBuilder::sphere(const Eigen::Vector3f& center, float radius, int rings, int segments, int material) {
  const std::uint32_t first = std::uint32_t(mesh_.positions.size());
  for (int r = 0; r <= rings; ++r) {
    const float theta = float(std::numbers::pi) * float(r) / float(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.f * float(std::numbers::pi) * float(s) / float(segments);
      vertex(center + radius * Eigen::Vector3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  auto at = [&](int r, int s) { return first + std::uint32_t(r * segments + (s % segments)); };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      if (r > 0) face(at(r, s), at(r + 1, s), at(r, s + 1), material);
      if (r + 1 < rings) face(at(r, s + 1), at(r + 1, s), at(r + 1, s + 1), material);
    }
  }
}

void SceneBuilder::room(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int floor_material, int wall_material) {
  auto p = [&](int x, int y, int z) { return Eigen::Vector3f(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z()); };
  quad(p(0, 0, 0), p(1, 0, 0), p(1, 1, 0), p(0, 1, 0), floor_material);  // floor, facing +z
  quad(p(0, 0, 1), p(0, 1, 1), p(1, 1, 1), p(1, 0, 1), wall_material);   // ceiling, facing -z
  quad(p(0, 0, 0), p(0, 0, 1), p(1, 0, 1), p(1, 0, 0), wall_material);   // y = lo, facing +y
  quad(p(0, 1, 0), p(1, 1, 0), p(1, 1, 1), p(0, 1, 1), wall_material);   // y = hi, facing -y
  quad(p(0, 0, 0), p(0, 1, 0), p(0, 1, 1), p(0, 0, 1), wall_material);   // x = lo, facing +x
  quad(p(1, 0, 0), p(1, 0, 1), p(1, 1, 1), p(1, 1, 0), wall_material);   // x = hi, facing -x
}

Scene SceneBuilder::build(const std::string& name) const {
  Scene s;
  s.source_path = name;
  s.format = "procedural";
  s.mesh = mesh_;
  s.materials = materials_;
  s.textures = textures_;
  s.world_bounds = bounds(s.mesh);
  s.file_bounds = s.world_bounds;
  // Moved-in strings: assigning the literals trips GCC 12's false -Wrestrict (bug 105329).
  s.normalization.unit = std::string("m");
  s.normalization.unit_reason = std::string("procedural");
  s.normalization.up = 'z';
  s.normalization.up_reason = "procedural";
  return s;
}

}  // namespace genzi::scene
