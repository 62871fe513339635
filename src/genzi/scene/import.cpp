#include "genzi/scene/import.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/scene/assimp_scene.h"
#include "genzi/scene/normalize.h"

namespace genzi::scene {
namespace {
namespace fs = std::filesystem;

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// A surface to work with: triangles, some of them with area.
void require_surface(const detail::FileScene& scene, const std::string& file) {
  const TriangleMesh& mesh = scene.mesh;
  if (mesh.faces.empty()) {
    std::string found = "no triangles";
    if (scene.point_primitives + scene.line_primitives > 0)
      found = fmt::format("{} points and {} lines but no triangles", scene.point_primitives, scene.line_primitives);
    throw Error("the scene has no surface", {.file = file, .value = found,
                                             .expected = "a triangle mesh (point clouds and line sets cannot be used)"});
  }
  const double diagonal = bounds(mesh).extent().norm();
  // Area below (1e-7 of the diagonal)^2 is float round-off, not a surface.
  const double tiny = 1e-14 * diagonal * diagonal;
  std::size_t degenerate = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.positions[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[f[2]].cast<double>();
    if (!((b - a).cross(c - a).norm() > tiny)) ++degenerate;
  }
  if (degenerate == mesh.faces.size())
    throw Error("every triangle of the scene is degenerate", {.file = file,
                                                              .value = fmt::format("{} triangles, none with area",
                                                                                   mesh.faces.size()),
                                                              .expected = "triangles that span a surface"});
  if (degenerate > 0)
    log::debug(fmt::format("{}: {} of {} triangles have no area (kept)", file, degenerate, mesh.faces.size()));
}

}  // namespace

void validate(const ImportOptions& options) {
  if (options.unit != "auto") metres_per_unit(options.unit, "unit");
  if (options.up != "auto" && options.up != "y" && options.up != "z")
    throw Error("unknown up axis", {.field = "up", .value = "'" + options.up + "'", .expected = "y, z or auto"});
}

Scene load_scene(const fs::path& path, const ImportOptions& options) {
  validate(options);
  const std::string file = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status))
    throw Error("scene file not found", {.file = file, .expected = "an existing scene file (glb, gltf, obj, ply, fbx, ...)"});
  if (!fs::is_regular_file(status))
    throw Error("not a regular file", {.file = file, .expected = "a scene file (glb, gltf, obj, ply, fbx, ...)"});

  Scene scene;
  scene.source_path = file;
  scene.format = lower_extension(path);
  detail::FileScene read = detail::read_file_scene(path, scene.format);
  if (read.point_primitives + read.line_primitives > 0 && !read.mesh.faces.empty())
    log::warn(fmt::format("{}: skipped {} points and {} lines (only triangles make a surface)", file,
                          read.point_primitives, read.line_primitives));
  require_surface(read, file);

  scene.file_bounds = bounds(read.mesh);
  scene.normalization = choose_normalization(read.mesh, read.convention, options.unit, options.up);
  apply(scene.normalization, read.mesh);
  scene.mesh = std::move(read.mesh);
  scene.materials = std::move(read.materials);
  scene.textures = std::move(read.textures);
  scene.world_bounds = bounds(scene.mesh);

  const Normalization& n = scene.normalization;
  log::info(fmt::format("{}: {} triangles, {} materials, {} textures", file, scene.mesh.num_faces(),
                        scene.materials.size(), scene.textures.size()));
  log::info(fmt::format("{}: unit {} ({})", file, n.unit, n.unit_reason));
  log::info(fmt::format("{}: up +{} ({})", file, n.up, n.up_reason));
  return scene;
}

}  // namespace genzi::scene
