#pragma once
// Internal to the scene module: a scene file read by Assimp, flattened into one triangle mesh in FILE
// coordinates (every node transform applied, nothing re-scaled or re-oriented). Assimp stays out of this header.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/scene/mesh.h"
#include "genzi/scene/normalize.h"

struct aiScene;

namespace genzi::scene::detail {

struct FileScene {
  TriangleMesh mesh;  // file coordinates
  std::vector<Material> materials;
  std::vector<Texture> textures;
  FormatConvention convention;
  std::vector<unsigned> material_uv_channel;  // per material: the UV set its base-colour texture uses
  std::size_t point_primitives = 0;  // skipped: they have no surface
  std::size_t line_primitives = 0;
};

// Reads `path` (whose format is `format`, the lower-case extension) with Assimp. Throws genzi::Error naming the
// file, with Assimp's message, when Assimp cannot read it.
FileScene read_file_scene(const std::filesystem::path& path, const std::string& format);

// The materials that `used` marks (indexed like the file's: Assimp adds a default material to every glTF, and files
// carry unused ones), in file order, with the base-colour textures they use (assimp_materials.cpp). Returns, for
// each file material, its index in out.materials, or -1. Missing or unreadable texture files are warned about and
// skipped; the material keeps its base colour.
std::vector<int> convert_materials(const aiScene& scene, const std::filesystem::path& scene_path,
                                   const std::vector<bool>& used, FileScene& out);

// The unit and up axis the format (or the file's metadata) declares.
FormatConvention format_convention(const aiScene& scene, const std::string& format, const std::string& file);

}  // namespace genzi::scene::detail
