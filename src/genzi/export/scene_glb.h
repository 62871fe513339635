#pragma once
// scene_with_human.glb: the scene and the posed human in one binary glTF 2.0 file, written with Assimp's "glb2"
// exporter, for Blender, three.js and any glTF viewer.
//
// Frame: glTF is +y up and metres, so the world frame (+z up) is written as (x, z, -y); a viewer shows the scene
// upright. The scene keeps its per-face materials: one mesh "scene_<material name>" per material that has faces
// (faces in scene order), with base colours, vertex normals, UVs and colours where the scene has them, and
// base-colour textures embedded as PNG. Each human is one mesh and node named HumanMesh::name with a plain material
// and smooth vertex normals. Nothing is referenced outside the file. Assimp's glTF exporter always merges identical
// vertices within a mesh, so a scene whose vertices repeat comes back with fewer vertices but the same faces. The
// file is written to a temporary name and renamed.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/scene/mesh.h"

namespace genzi::exporting {

struct HumanMesh {
  std::string name = "human";
  std::vector<Eigen::Vector3f> vertices;           // world frame
  std::vector<std::array<std::uint32_t, 3>> faces;
  Eigen::Vector4f color{0.62f, 0.62f, 0.62f, 1.f};  // linear RGBA base colour
};

// Throws genzi::Error naming the file when the file cannot be written, a face indexes past the vertices, a vertex is
// not finite, a per-vertex attribute or face_material does not match the mesh, or there are no faces at all.
// Faces whose material index is out of range are written with a plain default material.
void write_scene_with_humans_glb(const std::filesystem::path& path, const scene::Scene& scene,
                                 const std::vector<HumanMesh>& humans);

}  // namespace genzi::exporting
