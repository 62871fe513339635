#pragma once
// A description of a loaded scene: what `genzi scene info` prints and writes.
#include <nlohmann/json.hpp>
#include <string>

#include "genzi/scene/mesh.h"

namespace genzi::scene {

// Keys: source, format, triangles, vertices, materials, textures, textured_materials, has_uvs, has_vertex_colors,
// unit, unit_reason, metres_per_unit, up ("y" / "z"), up_reason, file_to_world (4x4, row-major nested arrays),
// file_bounds and world_bounds ({"min": [x,y,z], "max": [x,y,z]}, world in metres, +z up), file_extent and
// world_extent ([x,y,z]).
nlohmann::json scene_info_json(const Scene& scene);

// The same, as a few lines for people.
std::string scene_info_text(const Scene& scene);

}  // namespace genzi::scene
