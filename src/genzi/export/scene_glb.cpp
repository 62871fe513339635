// The aiScene is built by hand and handed to Assimp's glTF 2.0 exporter. Every array and object hung on it is
// allocated the way aiScene's destructor frees it (new[] arrays, new objects), and the scene is held by a
// unique_ptr from the start, so a throw half-way through frees what was built.
#include "genzi/export/scene_glb.h"

#include <assimp/GltfMaterial.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <assimp/Exporter.hpp>
#include <cstring>
#include <limits>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"

namespace genzi::exporting {
namespace {
namespace fs = std::filesystem;

constexpr std::uint32_t unassigned = std::numeric_limits<std::uint32_t>::max();

// glTF is +y up; the world is +z up: (x, y, z) -> (x, z, -y), a proper rotation, so winding is kept.
aiVector3D to_gltf(const Eigen::Vector3f& world) { return {world.x(), world.z(), -world.y()}; }

// Fails on what would make a broken or misleading file: faces past the vertices, attribute arrays of the wrong
// length, non-finite positions.
void check_mesh(const std::vector<Eigen::Vector3f>& positions, const std::vector<std::array<std::uint32_t, 3>>& faces,
                const std::string& what, const std::string& file) {
  for (std::size_t v = 0; v < positions.size(); ++v)
    if (!positions[v].allFinite())
      throw Error("cannot export a vertex that is not a finite point",
                  {.file = file, .field = fmt::format("{} vertex {}", what, v),
                   .value = fmt::format("({}, {}, {})", positions[v].x(), positions[v].y(), positions[v].z()),
                   .expected = "finite coordinates"});
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (const std::uint32_t index : faces[f])
      if (index >= positions.size())
        throw Error("cannot export a face that refers to a vertex that does not exist",
                    {.file = file, .field = fmt::format("{} face {}", what, f), .value = std::to_string(index),
                     .expected = fmt::format("a vertex index below {}", positions.size())});
}

void check_attribute(std::size_t size, std::size_t vertices, const char* name, const std::string& file) {
  if (size != 0 && size != vertices)
    throw Error("cannot export the scene: a per-vertex attribute does not match the vertices",
                {.file = file, .field = fmt::format("scene mesh {}", name), .value = std::to_string(size),
                 .expected = fmt::format("0 or {} entries", vertices)});
}

// The faces of one part of a triangle mesh as a self-contained aiMesh: each vertex used by them appears once, in
// order of first use, so faces and vertices keep the scene's order within the part.
class PartBuilder {
 public:
  explicit PartBuilder(const scene::TriangleMesh& mesh) : mesh_(mesh), local_(mesh.num_vertices(), unassigned) {}

  aiMesh* build(const std::vector<std::uint32_t>& faces, const std::string& name, unsigned material) {
    std::vector<std::uint32_t> used;
    for (const std::uint32_t f : faces)
      for (const std::uint32_t v : mesh_.faces[f])
        if (local_[v] == unassigned) {
          local_[v] = std::uint32_t(used.size());
          used.push_back(v);
        }

    auto out = std::make_unique<aiMesh>();
    out->mName = aiString(name);
    out->mMaterialIndex = material;
    out->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    const unsigned n = unsigned(used.size());
    out->mNumVertices = n;
    out->mVertices = new aiVector3D[n];
    for (unsigned i = 0; i < n; ++i) out->mVertices[i] = to_gltf(mesh_.positions[used[i]]);
    if (!mesh_.normals.empty()) {
      out->mNormals = new aiVector3D[n];
      // Import leaves (0, 0, 0) where a vertex has no normal (only zero-area faces around it, as in two window
      // frames of fzk_haus); glTF requires unit normals, and such a vertex shades nothing, so it gets world up.
      for (unsigned i = 0; i < n; ++i) {
        const Eigen::Vector3f& normal = mesh_.normals[used[i]];
        out->mNormals[i] = to_gltf(normal.squaredNorm() > 0 ? normal : Eigen::Vector3f::UnitZ());
      }
    }
    if (!mesh_.uvs.empty()) {
      // genzi keeps glTF's v-down texture coordinates; Assimp's are v-up and its glTF exporter flips them back.
      out->mNumUVComponents[0] = 2;
      out->mTextureCoords[0] = new aiVector3D[n];
      for (unsigned i = 0; i < n; ++i) {
        const Eigen::Vector2f& uv = mesh_.uvs[used[i]];
        out->mTextureCoords[0][i] = aiVector3D(uv.x(), 1.f - uv.y(), 0.f);
      }
    }
    if (!mesh_.colors.empty()) {
      out->mColors[0] = new aiColor4D[n];
      for (unsigned i = 0; i < n; ++i) {
        const Eigen::Vector4f& c = mesh_.colors[used[i]];
        out->mColors[0][i] = aiColor4D(c[0], c[1], c[2], c[3]);
      }
    }
    out->mNumFaces = unsigned(faces.size());
    out->mFaces = new aiFace[faces.size()];
    for (std::size_t k = 0; k < faces.size(); ++k) {
      aiFace& face = out->mFaces[k];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (int c = 0; c < 3; ++c) face.mIndices[c] = local_[mesh_.faces[faces[k]][c]];
    }
    for (const std::uint32_t v : used) local_[v] = unassigned;  // ready for the next part, without a full reset
    return out.release();
  }

 private:
  const scene::TriangleMesh& mesh_;
  std::vector<std::uint32_t> local_;  // scene vertex -> index in the part being built
};

// Area-weighted vertex normals, so viewers shade the human smoothly instead of faceting it.
std::vector<Eigen::Vector3f> vertex_normals(const HumanMesh& human) {
  std::vector<Eigen::Vector3f> normals(human.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : human.faces) {
    const Eigen::Vector3f n =
        (human.vertices[f[1]] - human.vertices[f[0]]).cross(human.vertices[f[2]] - human.vertices[f[0]]);
    for (const std::uint32_t v : f) normals[v] += n;
  }
  for (Eigen::Vector3f& n : normals) {
    const float length = n.norm();
    n = length > 0 ? Eigen::Vector3f(n / length) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

aiMesh* human_mesh(const HumanMesh& human, unsigned material) {
  auto out = std::make_unique<aiMesh>();
  out->mName = aiString(human.name);
  out->mMaterialIndex = material;
  out->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  const unsigned n = unsigned(human.vertices.size());
  const std::vector<Eigen::Vector3f> normals = vertex_normals(human);
  out->mNumVertices = n;
  out->mVertices = new aiVector3D[n];
  out->mNormals = new aiVector3D[n];
  for (unsigned i = 0; i < n; ++i) {
    out->mVertices[i] = to_gltf(human.vertices[i]);
    out->mNormals[i] = to_gltf(normals[i]);
  }
  out->mNumFaces = unsigned(human.faces.size());
  out->mFaces = new aiFace[human.faces.size()];
  for (std::size_t k = 0; k < human.faces.size(); ++k) {
    out->mFaces[k].mNumIndices = 3;
    out->mFaces[k].mIndices = new unsigned[3]{human.faces[k][0], human.faces[k][1], human.faces[k][2]};
  }
  return out.release();
}

aiMaterial* material(const std::string& name, const Eigen::Vector4f& color, bool double_sided, int embedded_texture,
                     bool texture_has_alpha) {
  auto out = std::make_unique<aiMaterial>();
  const aiString ai_name(name);
  out->AddProperty(&ai_name, AI_MATKEY_NAME);
  const aiColor4D base(color[0], color[1], color[2], color[3]);
  out->AddProperty(&base, 1, AI_MATKEY_BASE_COLOR);
  out->AddProperty(&base, 1, AI_MATKEY_COLOR_DIFFUSE);
  // Dielectric and matte: glTF's default metallicFactor of 1 would show furniture and skin as dark metal.
  const float metallic = 0.f, roughness = 1.f;
  out->AddProperty(&metallic, 1, AI_MATKEY_METALLIC_FACTOR);
  out->AddProperty(&roughness, 1, AI_MATKEY_ROUGHNESS_FACTOR);
  const int two_sided = double_sided ? 1 : 0;
  out->AddProperty(&two_sided, 1, AI_MATKEY_TWOSIDED);
  // A translucent colour blends; transparent texels in a texture are taken as cut-outs (leaves, fences, decals).
  const char* alpha_mode = color[3] < 1.f ? "BLEND" : texture_has_alpha ? "MASK" : nullptr;
  if (alpha_mode != nullptr) {
    const aiString mode(alpha_mode);
    out->AddProperty(&mode, AI_MATKEY_GLTF_ALPHAMODE);
  }
  if (embedded_texture >= 0) {
    // "*N" names the N-th aiScene texture: the exporter embeds its bytes in the GLB's binary chunk.
    const aiString path(fmt::format("*{}", embedded_texture));
    out->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_BASE_COLOR, 0));
    out->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_DIFFUSE, 0));
  }
  return out.release();
}

bool has_transparent_texels(const Image8& image) {
  if (image.channels != 2 && image.channels != 4) return false;
  for (std::size_t i = std::size_t(image.channels) - 1; i < image.data.size(); i += std::size_t(image.channels))
    if (image.data[i] < 255) return true;
  return false;
}

// The texture as PNG bytes in an aiTexture (mHeight 0 = compressed; mWidth = the byte count).
aiTexture* png_texture(const scene::Texture& texture, const std::string& file) {
  const Image8& image = texture.image;
  const int c = image.channels;
  const std::string what = fmt::format("scene texture '{}'", texture.name);
  if (!(c == 1 || c == 3 || c == 4) || image.width <= 0 || image.height <= 0 ||
      image.data.size() != std::size_t(image.width) * image.height * c)
    throw Error("cannot export a texture whose pixel buffer does not match its size",
                {.file = file, .field = what,
                 .value = fmt::format("{} bytes for {}x{}x{}", image.data.size(), image.width, image.height, c),
                 .expected = "width x height x channels bytes, 1, 3 or 4 channels"});
  const cv::Mat rgb(image.height, image.width, CV_8UC(c), const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  if (c == 3) cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  else if (c == 4) cv::cvtColor(rgb, bgr, cv::COLOR_RGBA2BGRA);
  else bgr = rgb;
  std::vector<std::uint8_t> png;
  bool ok = false;
  try {
    ok = cv::imencode(".png", bgr, png);
  } catch (const cv::Exception& e) {
    throw Error("cannot encode a texture as PNG", {.file = file, .field = what, .value = e.what()});
  }
  if (!ok || png.empty()) throw Error("cannot encode a texture as PNG", {.file = file, .field = what});

  auto out = std::make_unique<aiTexture>();
  out->mWidth = unsigned(png.size());
  out->mHeight = 0;
  std::strncpy(out->achFormatHint, "png", HINTMAXTEXTURELEN - 1);
  out->mFilename = aiString(texture.name);
  out->pcData = new aiTexel[(png.size() + sizeof(aiTexel) - 1) / sizeof(aiTexel)];
  std::memcpy(out->pcData, png.data(), png.size());
  return out.release();
}

// Hangs a list of owned pieces on the scene: ownership passes as soon as the array is in place.
template <class T>
void attach(std::vector<std::unique_ptr<T>>& items, T**& array, unsigned& count) {
  array = new T*[items.size()];
  for (std::size_t i = 0; i < items.size(); ++i) array[i] = items[i].release();
  count = unsigned(items.size());
  items.clear();
}

std::unique_ptr<aiScene> build_scene(const scene::Scene& scene, const std::vector<HumanMesh>& humans,
                                     const std::string& file) {
  const scene::TriangleMesh& mesh = scene.mesh;
  check_mesh(mesh.positions, mesh.faces, "scene mesh", file);
  check_attribute(mesh.normals.size(), mesh.num_vertices(), "normals", file);
  check_attribute(mesh.uvs.size(), mesh.num_vertices(), "uvs", file);
  check_attribute(mesh.colors.size(), mesh.num_vertices(), "colors", file);
  if (mesh.face_material.size() != mesh.num_faces())
    throw Error("cannot export the scene: face materials do not match the faces",
                {.file = file, .field = "scene mesh face_material", .value = std::to_string(mesh.face_material.size()),
                 .expected = fmt::format("{} entries", mesh.num_faces())});
  std::size_t human_faces = 0;
  for (const HumanMesh& human : humans) {
    check_mesh(human.vertices, human.faces, fmt::format("human \"{}\"", human.name), file);
    human_faces += human.faces.size();
  }
  if (mesh.num_faces() + human_faces == 0)
    throw Error("nothing to export: the scene and the humans have no faces", {.file = file});

  // Faces by material, in scene order; faces naming no valid material are kept under a plain default material.
  const std::size_t num_materials = scene.materials.size();
  std::vector<std::vector<std::uint32_t>> faces_of(num_materials + 1);
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    const std::int32_t m = mesh.face_material[f];
    faces_of[m >= 0 && std::size_t(m) < num_materials ? std::size_t(m) : num_materials].push_back(std::uint32_t(f));
  }

  std::vector<std::unique_ptr<aiMesh>> meshes;
  std::vector<std::unique_ptr<aiMaterial>> materials;
  std::vector<std::unique_ptr<aiTexture>> textures;
  std::vector<int> embedded(scene.textures.size(), -1);  // scene texture -> aiScene texture, once each
  PartBuilder parts(mesh);
  for (std::size_t m = 0; m <= num_materials; ++m) {
    if (faces_of[m].empty()) continue;
    const bool fallback = m == num_materials;
    const scene::Material source = fallback ? scene::Material{.name = "default"} : scene.materials[m];
    const std::string name = source.name.empty() ? fmt::format("material {}", m) : source.name;
    int texture = -1;
    bool texture_alpha = false;
    const int t = source.base_color_texture;
    if (t >= 0 && std::size_t(t) < scene.textures.size()) {
      if (embedded[t] < 0) {
        textures.emplace_back(png_texture(scene.textures[t], file));
        embedded[t] = int(textures.size()) - 1;
      }
      texture = embedded[t];
      texture_alpha = has_transparent_texels(scene.textures[t].image);
    }
    materials.emplace_back(material(name, source.base_color, source.double_sided, texture, texture_alpha));
    // Prefixed, so a scene material that happens to be called "human" cannot pass for a human.
    meshes.emplace_back(parts.build(faces_of[m], "scene_" + name, unsigned(materials.size() - 1)));
  }
  for (const HumanMesh& human : humans) {
    if (human.faces.empty()) continue;
    materials.emplace_back(material(human.name + " material", human.color, false, -1, false));
    meshes.emplace_back(human_mesh(human, unsigned(materials.size() - 1)));
  }

  auto out = std::make_unique<aiScene>();
  out->mRootNode = new aiNode("genzi");
  aiNode& root = *out->mRootNode;
  if (!meshes.empty()) {
    root.mChildren = new aiNode*[meshes.size()];
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      auto* node = new aiNode(meshes[i]->mName.C_Str());
      node->mParent = &root;
      node->mNumMeshes = 1;
      node->mMeshes = new unsigned[1]{unsigned(i)};
      root.mChildren[root.mNumChildren++] = node;
    }
  }
  attach(meshes, out->mMeshes, out->mNumMeshes);
  attach(materials, out->mMaterials, out->mNumMaterials);
  attach(textures, out->mTextures, out->mNumTextures);
  return out;
}

}  // namespace

void write_scene_with_humans_glb(const fs::path& path, const scene::Scene& scene,
                                 const std::vector<HumanMesh>& humans) {
  const std::string file = path.string();
  const std::unique_ptr<aiScene> ai_scene = build_scene(scene, humans, file);
  try {
    write_atomically(path, [&](const fs::path& temp) {
      Assimp::Exporter exporter;
      aiReturn result = aiReturn_FAILURE;
      try {
        result = exporter.Export(ai_scene.get(), "glb2", temp.string(), aiProcess_ValidateDataStructure);
      } catch (const std::exception& e) {  // Assimp reports through GetErrorString, but some paths throw
        throw Error(fmt::format("cannot write the GLB: {}", e.what()), {.file = file});
      }
      if (result != aiReturn_SUCCESS)
        throw Error(fmt::format("cannot write the GLB: {}", exporter.GetErrorString()), {.file = file});
      std::error_code ec;
      if (!fs::is_regular_file(temp, ec) || fs::file_size(temp, ec) == 0)
        throw Error("cannot write the GLB: the exporter wrote nothing", {.file = file});
    });
  } catch (const fs::filesystem_error& e) {  // creating the folder or renaming into place
    throw Error(fmt::format("cannot write the GLB: {}", e.code().message()), {.file = file});
  }
}

}  // namespace genzi::exporting
