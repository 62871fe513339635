#include "genzi/scene/scene_info.h"

#include <fmt/format.h>

#include <algorithm>

namespace genzi::scene {
namespace {

nlohmann::json vec3(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json box_json(const AxisBox& box) { return {{"min", vec3(box.min)}, {"max", vec3(box.max)}}; }

std::size_t textured_materials(const Scene& scene) {
  return std::size_t(std::count_if(scene.materials.begin(), scene.materials.end(),
                                   [](const Material& m) { return m.base_color_texture >= 0; }));
}

std::string vec_text(const Eigen::Vector3d& v) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z()); }

}  // namespace

nlohmann::json scene_info_json(const Scene& scene) {
  const Normalization& n = scene.normalization;
  nlohmann::json matrix = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(n.file_to_world(r, c));
    matrix.push_back(row);
  }
  return {
      {"source", scene.source_path},
      {"format", scene.format},
      {"triangles", scene.mesh.num_faces()},
      {"vertices", scene.mesh.num_vertices()},
      {"materials", scene.materials.size()},
      {"textures", scene.textures.size()},
      {"textured_materials", textured_materials(scene)},
      {"has_uvs", !scene.mesh.uvs.empty()},
      {"has_vertex_colors", !scene.mesh.colors.empty()},
      {"unit", n.unit},
      {"unit_reason", n.unit_reason},
      {"metres_per_unit", n.metres_per_unit},
      {"up", std::string(1, n.up)},
      {"up_reason", n.up_reason},
      {"file_to_world", matrix},
      {"file_bounds", box_json(scene.file_bounds)},
      {"world_bounds", box_json(scene.world_bounds)},
      {"file_extent", vec3(scene.file_bounds.extent())},
      {"world_extent", vec3(scene.world_bounds.extent())},
  };
}

std::string scene_info_text(const Scene& scene) {
  const Normalization& n = scene.normalization;
  std::string out = fmt::format("{} ({})\n", scene.source_path, scene.format);
  out += fmt::format("  {} triangles, {} vertices, {} materials ({} textured), {} textures; UVs {}, vertex colours {}\n",
                     scene.mesh.num_faces(), scene.mesh.num_vertices(), scene.materials.size(),
                     textured_materials(scene), scene.textures.size(), scene.mesh.uvs.empty() ? "no" : "yes",
                     scene.mesh.colors.empty() ? "no" : "yes");
  out += fmt::format("  unit: {} ({:g} m per unit): {}\n", n.unit, n.metres_per_unit, n.unit_reason);
  out += fmt::format("  up:   +{}: {}\n", n.up, n.up_reason);
  out += fmt::format("  file bounds:  min {} max {} extent {}\n", vec_text(scene.file_bounds.min),
                     vec_text(scene.file_bounds.max), vec_text(scene.file_bounds.extent()));
  out += fmt::format("  world bounds: min {} max {} extent {} (metres, +z up)\n", vec_text(scene.world_bounds.min),
                     vec_text(scene.world_bounds.max), vec_text(scene.world_bounds.extent()));
  return out;
}

}  // namespace genzi::scene
