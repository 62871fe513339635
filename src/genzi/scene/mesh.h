#pragma once
// The scene as the rest of genzi sees it: one flattened triangle mesh in the world frame (metres, +z up)
// with per-face materials, plus what import did to get there.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "genzi/core/image.h"

namespace genzi::scene {

struct Material {
  std::string name;
  Eigen::Vector4f base_color{1.f, 1.f, 1.f, 1.f};  // linear RGBA factor (glTF baseColorFactor / MTL Kd)
  int base_color_texture = -1;                     // index into Scene::textures, -1 = none
  bool double_sided = true;
};

// Sampled with repeat wrapping (glTF's default); import does not record per-texture wrap modes.
struct Texture {
  std::string name;  // file name or "*N" for embedded textures
  Image8 image;      // sRGB-encoded RGBA, as stored in the file
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::array<std::uint32_t, 3>> faces;
  // Optional per-vertex attributes: empty, or one entry per position.
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector2f> uvs;     // texture coordinates, v pointing down the image (glTF convention)
  std::vector<Eigen::Vector4f> colors;  // linear RGBA vertex colours
  std::vector<std::int32_t> face_material;  // one per face, index into Scene::materials

  std::size_t num_vertices() const { return positions.size(); }
  std::size_t num_faces() const { return faces.size(); }
};

struct AxisBox {
  Eigen::Vector3d min{0, 0, 0};
  Eigen::Vector3d max{0, 0, 0};
  Eigen::Vector3d extent() const { return max - min; }
};

AxisBox bounds(const TriangleMesh& mesh);

// What import chose to turn file coordinates into world coordinates, and why.
struct Normalization {
  std::string unit;           // "m", "cm", "mm" or "in"
  double metres_per_unit = 1;
  std::string unit_reason;
  char up = 'z';              // 'y' or 'z': the file's up axis
  std::string up_reason;
  Eigen::Matrix4d file_to_world = Eigen::Matrix4d::Identity();  // world = file_to_world * [file, 1]

  Eigen::Vector3d to_world(const Eigen::Vector3d& file_point) const;
  Eigen::Vector3d to_file(const Eigen::Vector3d& world_point) const;
};

struct Scene {
  std::string source_path;
  std::string format;  // "glb", "gltf", "obj", "ply", "fbx", ... (the file extension, lower case)
  TriangleMesh mesh;   // world frame
  std::vector<Material> materials;
  std::vector<Texture> textures;
  Normalization normalization;
  AxisBox file_bounds;   // in file units and axes
  AxisBox world_bounds;  // metres, +z up
};

}  // namespace genzi::scene
