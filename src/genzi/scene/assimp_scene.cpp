#include "genzi/scene/assimp_scene.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "genzi/core/color.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"

namespace genzi::scene::detail {
namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

std::string mesh_label(const aiMesh& mesh) {
  return mesh.mName.length > 0 ? fmt::format("mesh {}", mesh.mName.C_Str()) : std::string("unnamed mesh");
}

bool has_triangles(const aiMesh& mesh) {
  for (unsigned f = 0; f < mesh.mNumFaces; ++f)
    if (mesh.mFaces[f].mNumIndices == 3) return true;
  return false;
}

struct Instance {
  const aiMesh* mesh;
  Eigen::Matrix4d transform;  // the node's global transform
};

// Every mesh placed by every node that holds it, in file order, with all node transforms applied.
std::vector<Instance> instances(const aiScene& scene, const std::string& file) {
  std::vector<Instance> out;
  if (scene.mRootNode == nullptr) {
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) out.push_back({scene.mMeshes[i], Eigen::Matrix4d::Identity()});
    return out;
  }
  // An explicit stack, so a deeply nested file cannot overflow the call stack.
  std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> stack{{scene.mRootNode, Eigen::Matrix4d::Identity()}};
  while (!stack.empty()) {
    const auto [node, parent] = stack.back();
    stack.pop_back();
    const Eigen::Matrix4d global = parent * to_eigen(node->mTransformation);
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const unsigned index = node->mMeshes[i];
      if (index >= scene.mNumMeshes)
        throw Error("corrupt scene: a node refers to a mesh that does not exist",
                    {.file = file, .field = fmt::format("node {}", node->mName.C_Str()),
                     .value = std::to_string(index), .expected = fmt::format("below {}", scene.mNumMeshes)});
      out.push_back({scene.mMeshes[index], global});
    }
    // Children pushed in reverse so they are visited in file order (faces keep the file's order).
    for (unsigned c = node->mNumChildren; c-- > 0;) stack.emplace_back(node->mChildren[c], global);
  }
  return out;
}

// Which of the file's materials the surface uses.
std::vector<bool> used_materials(const aiScene& scene, const std::vector<Instance>& placed, const std::string& file) {
  std::vector<bool> used(scene.mNumMaterials, false);
  for (const Instance& instance : placed) {
    const aiMesh& mesh = *instance.mesh;
    if (!has_triangles(mesh)) continue;
    if (mesh.mMaterialIndex >= scene.mNumMaterials)
      throw Error("corrupt scene: a mesh names a material that does not exist",
                  {.file = file, .field = mesh_label(mesh), .value = std::to_string(mesh.mMaterialIndex),
                   .expected = fmt::format("a material index below {}", scene.mNumMaterials)});
    used[mesh.mMaterialIndex] = true;
  }
  return used;
}

// Appends meshes, placed by their node's global transform, to one triangle mesh. Per-vertex attributes that only
// some meshes have are filled for the others (UV 0, white) and dropped at the end when no mesh had them.
class Flattener {
 public:
  Flattener(FileScene& out, std::string file, bool colors_are_srgb, std::vector<int> material_index)
      : out_(out), file_(std::move(file)), colors_are_srgb_(colors_are_srgb), material_index_(std::move(material_index)) {}

  void append(const aiMesh& mesh, const Eigen::Matrix4d& transform) {
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const unsigned n = mesh.mFaces[f].mNumIndices;
      if (n == 1) ++out_.point_primitives;
      else if (n == 2) ++out_.line_primitives;
    }
    if (mesh.mNumFaces == 0) out_.point_primitives += mesh.mNumVertices;  // a bare point cloud
    if (!has_triangles(mesh)) return;
    const int material = material_index_[mesh.mMaterialIndex];  // checked by used_materials

    TriangleMesh& m = out_.mesh;
    const std::size_t base = m.positions.size();
    if (base + mesh.mNumVertices > std::size_t(UINT32_MAX))
      throw Error("scene too large", {.file = file_, .expected = "fewer than 2^32 vertices"});
    const Eigen::Matrix3d linear = transform.topLeftCorner<3, 3>();
    const Eigen::Vector3d offset = transform.topRightCorner<3, 1>();
    // Normals go through the cofactor matrix (det * inverse transpose, defined even when det = 0), with the sign
    // of det so that they keep pointing outwards under a mirroring node transform.
    Eigen::Matrix3d cofactor;
    cofactor << linear.col(1).cross(linear.col(2)), linear.col(2).cross(linear.col(0)),
        linear.col(0).cross(linear.col(1));
    const double det = linear.determinant();
    if (det < 0) cofactor = -cofactor;

    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector3f q = (linear * Eigen::Vector3d(p.x, p.y, p.z) + offset).cast<float>();
      if (!q.allFinite())  // NaN/Inf in the file, or beyond float range once placed
        throw Error("vertex coordinate is not a finite number",
                    {.file = file_, .field = fmt::format("{} vertex {}", mesh_label(mesh), v),
                     .value = fmt::format("({}, {}, {})", p.x, p.y, p.z), .expected = "finite coordinates"});
      m.positions.push_back(q);
    }

    if (mesh.HasNormals()) {
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const aiVector3D& n = mesh.mNormals[v];
        Eigen::Vector3d q = cofactor * Eigen::Vector3d(n.x, n.y, n.z);
        const double length = q.norm();
        q = length > 0 && std::isfinite(length) ? Eigen::Vector3d(q / length) : Eigen::Vector3d::Zero();
        m.normals.push_back(q.cast<float>());
      }
    } else {
      m.normals.resize(m.positions.size(), Eigen::Vector3f::Zero());
      all_have_normals_ = false;
    }

    const unsigned channel = out_.material_uv_channel[material];
    if (channel < AI_MAX_NUMBER_OF_TEXTURECOORDS && mesh.HasTextureCoords(channel)) {
      any_uvs_ = true;
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const aiVector3D& t = mesh.mTextureCoords[channel][v];
        m.uvs.emplace_back(t.x, t.y);
      }
    } else {
      m.uvs.resize(m.positions.size(), Eigen::Vector2f::Zero());
    }

    if (mesh.HasVertexColors(0)) {
      any_colors_ = true;
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const aiColor4D& c = mesh.mColors[0][v];
        Eigen::Vector4f rgba(c.r, c.g, c.b, c.a);
        if (colors_are_srgb_)
          for (int i = 0; i < 3; ++i) rgba[i] = srgb_to_linear(rgba[i]);
        m.colors.push_back(rgba);
      }
    } else {
      m.colors.resize(m.positions.size(), Eigen::Vector4f::Ones());
    }

    // A mirroring transform reverses the winding; swapping two corners restores the file's front faces.
    const bool flip = det < 0;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;
      std::array<std::uint32_t, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices)
          throw Error("corrupt scene: a face refers to a vertex that does not exist",
                      {.file = file_, .field = fmt::format("{} face {}", mesh_label(mesh), f),
                       .value = std::to_string(face.mIndices[k]),
                       .expected = fmt::format("a vertex index below {}", mesh.mNumVertices)});
        tri[k] = static_cast<std::uint32_t>(base + face.mIndices[k]);
      }
      if (flip) std::swap(tri[1], tri[2]);
      m.faces.push_back(tri);
      m.face_material.push_back(material);
    }
  }

  void finish() {
    TriangleMesh& m = out_.mesh;
    if (!all_have_normals_) m.normals.clear();
    if (!any_uvs_) m.uvs.clear();
    if (!any_colors_) m.colors.clear();
  }

 private:
  FileScene& out_;
  std::string file_;
  bool colors_are_srgb_;
  std::vector<int> material_index_;
  bool all_have_normals_ = true;
  bool any_uvs_ = false;
  bool any_colors_ = false;
};

std::optional<double> metadata_number(const aiMetadata* metadata, const char* key) {
  if (metadata == nullptr) return std::nullopt;
  // Looked up by hand: aiMetadata::Get(key, value) needs the stored type known in advance, and FBX files differ
  // (UnitScaleFactor is a float from Assimp but may be a double elsewhere).
  const aiMetadataEntry* entry = nullptr;
  for (unsigned i = 0; i < metadata->mNumProperties; ++i)
    if (std::strcmp(metadata->mKeys[i].C_Str(), key) == 0) entry = &metadata->mValues[i];
  if (entry == nullptr || entry->mData == nullptr) return std::nullopt;
  switch (entry->mType) {
    case AI_INT32: return *static_cast<const std::int32_t*>(entry->mData);
    case AI_UINT64: return double(*static_cast<const std::uint64_t*>(entry->mData));
    case AI_FLOAT: return *static_cast<const float*>(entry->mData);
    case AI_DOUBLE: return *static_cast<const double*>(entry->mData);
    default: return std::nullopt;
  }
}

FormatConvention fbx_convention(const aiScene& scene, const std::string& file) {
  FormatConvention out;
  out.usual_up = 'y';
  out.usual_up_source = "FBX's default axis";
  if (const auto cm = metadata_number(scene.mMetaData, "UnitScaleFactor")) {
    for (const auto& [unit, cm_per_unit] : {std::pair{"m", 100.0}, {"cm", 1.0}, {"mm", 0.1}, {"in", 2.54}})
      if (std::abs(*cm / cm_per_unit - 1) < 1e-3) {
        out.unit = unit;
        out.unit_source = fmt::format("the FBX file's UnitScaleFactor is {:g} cm per unit", *cm);
      }
    if (out.unit.empty())
      log::warn(fmt::format("{}: FBX UnitScaleFactor {:g} cm per unit is none of m, cm, mm, in; ignoring it (use "
                            "--unit)",
                            file, *cm));
  }
  const auto axis = metadata_number(scene.mMetaData, "UpAxis");
  const auto sign = metadata_number(scene.mMetaData, "UpAxisSign");
  if (axis && (!sign || *sign > 0) && (*axis == 1 || *axis == 2)) {
    out.up = *axis == 1 ? 'y' : 'z';
    out.up_source = fmt::format("the FBX file's UpAxis is {} (+{})", int(*axis), out.up);
  } else if (axis) {
    log::warn(fmt::format("{}: FBX UpAxis {} sign {} is neither +y nor +z; guessing the up axis instead", file,
                          int(*axis), sign ? int(*sign) : 1));
  }
  return out;
}

}  // namespace

FormatConvention format_convention(const aiScene& scene, const std::string& format, const std::string& file) {
  if (format == "gltf" || format == "glb")
    return {.unit = "m", .unit_source = "glTF 2.0 specifies metres", .up = 'y', .up_source = "glTF 2.0 specifies +y up"};
  if (format == "fbx") return fbx_convention(scene, file);
  if (format == "dae" || format == "zae")
    return {.unit = "m",
            .unit_source = "Collada: Assimp applies the file's <unit> scale, giving metres",
            .up = 'y',
            .up_source = "Collada: Assimp turns the file's <up_axis> into +y"};
  FormatConvention out;
  // OBJ files mostly come from DCC tools that write +y up; PLY and STL mostly from scanners, CAD and Blender (+z).
  if (format == "obj") {
    out.usual_up = 'y';
    out.usual_up_source = "what OBJ exporters usually write";
  } else if (format == "ply" || format == "stl") {
    out.usual_up = 'z';
    out.usual_up_source = "what " + format + " files from scanners and CAD usually have";
  }
  return out;
}

FileScene read_file_scene(const std::filesystem::path& path, const std::string& format) {
  const std::string file = path.string();
  Assimp::Importer importer;
  // Smooth normals only where the file has none, with a crease angle so boxes keep their edges.
  importer.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 45.f);
  // No JoinIdenticalVertices and no PreTransformVertices: vertices keep the file's order and count (UV seams and
  // per-vertex data stay as authored), and node transforms are applied below, where mirroring is handled.
  // FlipUVs turns Assimp's v-up texture coordinates into v-down (glTF's convention, the image's row order).
  const unsigned flags = aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_FlipUVs;
  const std::string expected = format.empty() ? "a scene file Assimp can read" : "a valid, complete ." + format + " file";
  const aiScene* scene = nullptr;
  try {  // Assimp reports through GetErrorString, but a build without its global catch lets exceptions through
    scene = importer.ReadFile(file, flags);
  } catch (const std::exception& e) {
    throw Error(fmt::format("cannot import the scene: {}", e.what()), {.file = file, .expected = expected});
  }
  if (scene == nullptr)
    throw Error(fmt::format("cannot import the scene: {}", importer.GetErrorString()),
                {.file = file, .expected = expected});

  FileScene out;
  out.convention = format_convention(*scene, format, file);
  const std::vector<Instance> placed = instances(*scene, file);
  const std::vector<int> material_index = convert_materials(*scene, path, used_materials(*scene, placed, file), out);
  // Vertex colours in PLY are 8-bit display colours (scanner RGB), i.e. sRGB; glTF's are linear by spec, and the
  // other formats have no rule, so theirs are taken as stored.
  Flattener flattener(out, file, format == "ply", material_index);
  for (const Instance& instance : placed) flattener.append(*instance.mesh, instance.transform);
  flattener.finish();
  return out;
}

}  // namespace genzi::scene::detail
