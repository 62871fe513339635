#pragma once
// Loading a scene file into the world frame (metres, +z up): any format Assimp reads (glTF/GLB, OBJ+MTL, PLY,
// FBX, Collada, STL, ...), flattened into one triangle mesh with per-face materials.
#include <filesystem>
#include <string>

#include "genzi/scene/mesh.h"

namespace genzi::scene {

struct ImportOptions {
  std::string unit = "auto";  // "m", "cm", "mm", "in", or "auto" (see normalize.h for how auto decides)
  std::string up = "auto";    // "y", "z", or "auto": the file's up axis
};

// Reads, flattens (node transforms applied, triangulated, vertices neither merged nor reordered) and normalises a
// scene. Throws genzi::Error naming the file for a missing, unreadable or corrupt file, a file without triangles,
// non-finite vertices, or a surface whose every triangle is degenerate. Skipped parts (points and lines, missing
// texture files) are logged as warnings.
Scene load_scene(const std::filesystem::path& path, const ImportOptions& options = {});

// Throws genzi::Error (field "unit" / "up") unless the options hold known values.
void validate(const ImportOptions& options);

}  // namespace genzi::scene
