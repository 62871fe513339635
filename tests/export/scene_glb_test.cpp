#include "genzi/export/scene_glb.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "genzi/core/atomic_file.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/import.h"
#include "genzi/scene/scene_builder.h"
#include "test_errors.h"
#include "test_gltf_validator.h"
#include "test_paths.h"

namespace genzi::exporting {
namespace {
namespace fs = std::filesystem;
using scene::Scene;

// A small closed tetrahedron standing at `base` (world frame), for a human stand-in.
HumanMesh tetrahedron(const std::string& name, const Eigen::Vector3f& base) {
  HumanMesh human;
  human.name = name;
  human.vertices = {base + Eigen::Vector3f(-0.2f, -0.1f, 0.f), base + Eigen::Vector3f(0.2f, -0.1f, 0.f),
                    base + Eigen::Vector3f(0.f, 0.25f, 0.f), base + Eigen::Vector3f(0.f, 0.f, 1.7f)};
  human.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  return human;
}

// One exported triangle as the file should give it back: its corners and their attributes, in world terms.
struct Corner {
  Eigen::Vector3f position;
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();
  Eigen::Vector4f color = Eigen::Vector4f::Ones();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
};
using Triangle = std::array<Corner, 3>;

// The writer's documented order: the scene's faces grouped by material (materials in index order, faces in scene
// order within each), then each human.
std::vector<Triangle> expected_triangles(const Scene& scene, const std::vector<HumanMesh>& humans) {
  std::vector<Triangle> out;
  const scene::TriangleMesh& m = scene.mesh;
  for (std::size_t material = 0; material < scene.materials.size(); ++material)
    for (std::size_t f = 0; f < m.num_faces(); ++f) {
      if (std::size_t(m.face_material[f]) != material) continue;
      Triangle t;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = m.faces[f][k];
        t[k].position = m.positions[v];
        if (!m.uvs.empty()) t[k].uv = m.uvs[v];
        if (!m.colors.empty()) t[k].color = m.colors[v];
        if (!m.normals.empty()) t[k].normal = m.normals[v];
      }
      out.push_back(t);
    }
  for (const HumanMesh& human : humans)
    for (const auto& f : human.faces) {
      Triangle t;
      for (int k = 0; k < 3; ++k) t[k].position = human.vertices[f[k]];
      out.push_back(t);
    }
  return out;
}

// Assimp's glTF exporter always runs JoinIdenticalVertices, so the file holds, per mesh (per material), one vertex
// per distinct corner: a written scene has fewer vertices than it was given when its vertices repeat.
std::size_t distinct_corners(const std::vector<Triangle>& triangles, const std::vector<int>& part_of) {
  std::set<std::vector<float>> seen;
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (const Corner& c : triangles[f]) {
      std::vector<float> key = {float(part_of[f])};
      for (const float x : c.position) key.push_back(x);
      for (const float x : c.uv) key.push_back(x);
      for (const float x : c.color) key.push_back(x);
      for (const float x : c.normal) key.push_back(x);
      seen.insert(key);
    }
  return seen.size();
}

struct Checks {
  bool uvs = false, colors = false, normals = false;
};

// Face by face, the re-imported scene (already back in the world frame) against what was written.
void expect_round_trip(const Scene& loaded, const std::vector<Triangle>& expected, Checks checks) {
  const scene::TriangleMesh& m = loaded.mesh;
  ASSERT_EQ(m.num_faces(), expected.size());
  if (checks.uvs) {
    ASSERT_EQ(m.uvs.size(), m.num_vertices());
  }
  if (checks.colors) {
    ASSERT_EQ(m.colors.size(), m.num_vertices());
  }
  if (checks.normals) {
    ASSERT_EQ(m.normals.size(), m.num_vertices());
  }
  int bad = 0;
  for (std::size_t f = 0; f < expected.size() && bad < 5; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = m.faces[f][k];
      const Corner& want = expected[f][k];
      const bool ok = (m.positions[v] - want.position).norm() < 1e-6f &&
                      (!checks.uvs || (m.uvs[v] - want.uv).cwiseAbs().maxCoeff() < 1e-5f) &&
                      (!checks.colors || (m.colors[v] - want.color).cwiseAbs().maxCoeff() < 1e-6f) &&
                      (!checks.normals || (m.normals[v] - want.normal).norm() < 1e-5f);
      if (!ok) {
        ++bad;
        ADD_FAILURE() << "face " << f << " corner " << k << ": got position " << m.positions[v].transpose()
                      << (checks.uvs ? " uv " : "") << (checks.uvs ? m.uvs[v].transpose() : Eigen::RowVector2f())
                      << ", expected " << want.position.transpose() << " uv " << want.uv.transpose();
      }
    }
}

TEST(SceneGlb, BuiltinRoomAndHumansComeBackInTheWorldFrame) {
  const Scene room = scene::make_builtin_room();
  const std::vector<HumanMesh> humans = {tetrahedron("human", {1.f, 0.5f, 0.f}),
                                         tetrahedron("human_2", {-1.f, -0.5f, 0.45f})};
  const fs::path path = test::scratch_dir("scene_glb_room") / "scene_with_human.glb";
  write_scene_with_humans_glb(path, room, humans);

  for (const std::string up : {"auto", "y"}) {
    const Scene loaded = scene::load_scene(path, {.unit = "auto", .up = up});
    EXPECT_EQ(loaded.normalization.up, 'y') << up;
    EXPECT_EQ(loaded.normalization.unit, "m") << up;
    const std::vector<Triangle> expected = expected_triangles(room, humans);
    expect_round_trip(loaded, expected, {});
    // Faces of one material share a part; each human is a part of its own.
    std::vector<int> part_of;
    for (std::size_t material = 0; material < room.materials.size(); ++material)
      part_of.resize(part_of.size() + std::count(room.mesh.face_material.begin(), room.mesh.face_material.end(),
                                                 int(material)),
                     int(material));
    for (std::size_t h = 0; h < humans.size(); ++h)
      part_of.resize(part_of.size() + humans[h].faces.size(), int(room.materials.size() + h));
    EXPECT_EQ(loaded.mesh.num_vertices(), distinct_corners(expected, part_of));
    // Materials with faces come back in order with their colours, then one per human.
    std::size_t used = 0;
    for (std::size_t i = 0; i < room.materials.size(); ++i) {
      if (std::find(room.mesh.face_material.begin(), room.mesh.face_material.end(), int(i)) ==
          room.mesh.face_material.end())
        continue;
      ASSERT_LT(used, loaded.materials.size());
      EXPECT_TRUE(loaded.materials[used].base_color.isApprox(room.materials[i].base_color, 1e-6f)) << i;
      ++used;
    }
    ASSERT_EQ(loaded.materials.size(), used + humans.size());
    EXPECT_TRUE(loaded.materials[used].base_color.isApprox(humans[0].color, 1e-6f));
  }

  // Humans are meshes and nodes of their own, by name.
  Assimp::Importer importer;
  const aiScene* file = importer.ReadFile(path.string(), 0);
  ASSERT_NE(file, nullptr) << importer.GetErrorString();
  for (const HumanMesh& human : humans) {
    const aiMesh* mesh = nullptr;
    for (unsigned i = 0; i < file->mNumMeshes; ++i)
      if (human.name == file->mMeshes[i]->mName.C_Str()) mesh = file->mMeshes[i];
    ASSERT_NE(mesh, nullptr) << human.name;
    EXPECT_EQ(mesh->mNumVertices, 4u);
    EXPECT_EQ(mesh->mNumFaces, 4u);
    EXPECT_TRUE(mesh->HasNormals());
    // glTF frame: the apex 1.7 m above the base is 1.7 m up +y.
    float top = -1e9f;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) top = std::max(top, mesh->mVertices[v].y);
    EXPECT_NEAR(top, human.vertices[3].z(), 1e-6f);
    EXPECT_NE(file->mRootNode->FindNode(human.name.c_str()), nullptr) << human.name;
  }
}

// A textured quad (a texture with distinct texels, UVs away from any symmetry, so a flip in v shows), with
// per-vertex normals and colours, and a second, one-sided, untextured material.
Scene textured_scene() {
  Image8 image(5, 3, 4);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      image.at(x, y, 0) = std::uint8_t(40 * x + 7);
      image.at(x, y, 1) = std::uint8_t(80 * y + 3);
      image.at(x, y, 2) = std::uint8_t(11 * (x + y));
      image.at(x, y, 3) = 255;
    }
  scene::SceneBuilder builder;
  const int checker = builder.material({0.9f, 0.8f, 0.7f}, builder.texture(image, "checker.png"));
  const int plain = builder.material({0.2f, 0.4f, 0.6f});
  const Eigen::Vector2f uvs[4] = {{0.1f, 0.2f}, {0.9f, 0.25f}, {0.8f, 0.95f}, {0.05f, 0.7f}};
  builder.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, checker, uvs);
  builder.box({0.2f, 0.2f, 0.f}, {0.5f, 0.6f, 0.4f}, plain);
  Scene scene = builder.build("textured");
  scene.materials[plain].double_sided = false;
  scene::TriangleMesh& m = scene.mesh;
  m.normals.assign(m.num_vertices(), Eigen::Vector3f::Zero());
  for (const auto& f : m.faces) {
    const Eigen::Vector3f n = (m.positions[f[1]] - m.positions[f[0]]).cross(m.positions[f[2]] - m.positions[f[0]]);
    for (const std::uint32_t v : f) m.normals[v] = n.normalized();
  }
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    m.colors.emplace_back(0.1f * float(v % 10), 0.5f, 1.f - 0.05f * float(v % 20), 1.f);
  return scene;
}

TEST(SceneGlb, TexturesAreEmbeddedAndUvsRoundTrip) {
  const Scene scene = textured_scene();
  const fs::path path = test::scratch_dir("scene_glb_textured") / "textured.glb";
  write_scene_with_humans_glb(path, scene, {});

  const Scene loaded = scene::load_scene(path);
  expect_round_trip(loaded, expected_triangles(scene, {}), {.uvs = true, .colors = true, .normals = true});
  ASSERT_EQ(loaded.textures.size(), 1u);
  const Image8& original = scene.textures[0].image;
  const Image8& back = loaded.textures[0].image;
  EXPECT_EQ(back.width, original.width);
  EXPECT_EQ(back.height, original.height);
  EXPECT_EQ(back.channels, 4);
  EXPECT_EQ(back.data, original.data);  // PNG is lossless
  ASSERT_EQ(loaded.materials.size(), 2u);
  EXPECT_EQ(loaded.materials[0].base_color_texture, 0);
  EXPECT_TRUE(loaded.materials[0].base_color.isApprox(scene.materials[0].base_color, 1e-6f));
  EXPECT_EQ(loaded.materials[1].base_color_texture, -1);
  EXPECT_TRUE(loaded.materials[0].double_sided);
  EXPECT_FALSE(loaded.materials[1].double_sided);

  Assimp::Importer importer;
  const aiScene* file = importer.ReadFile(path.string(), 0);
  ASSERT_NE(file, nullptr) << importer.GetErrorString();
  ASSERT_GT(file->mNumTextures, 0u);
  EXPECT_EQ(file->mTextures[0]->mHeight, 0u);  // compressed bytes
  EXPECT_STREQ(file->mTextures[0]->achFormatHint, "png");
}

TEST(SceneGlb, ShippedTexturedSceneRoundTrips) {
  const fs::path source = test::scenes_dir() / "kenney_platformer_level" / "kenney_platformer_level.glb";
  if (!fs::exists(source)) GTEST_SKIP() << "no " << source;
  const Scene scene = scene::load_scene(source);
  ASSERT_FALSE(scene.textures.empty());
  const fs::path path = test::scratch_dir("scene_glb_shipped") / "kenney.glb";
  write_scene_with_humans_glb(path, scene, {tetrahedron("human", {0.f, 0.f, 0.f})});

  const Scene loaded = scene::load_scene(path);
  std::vector<Triangle> expected = expected_triangles(scene, {});
  const scene::TriangleMesh& m = loaded.mesh;
  ASSERT_EQ(m.num_faces(), expected.size() + 4);
  Scene without_human = loaded;
  without_human.mesh.faces.resize(expected.size());
  expect_round_trip(without_human, expected, {.uvs = true, .normals = true});
  ASSERT_EQ(loaded.textures.size(), scene.textures.size());
  for (std::size_t t = 0; t < scene.textures.size(); ++t) {
    EXPECT_EQ(loaded.textures[t].image.width, scene.textures[t].image.width);
    EXPECT_EQ(loaded.textures[t].image.height, scene.textures[t].image.height);
    EXPECT_EQ(loaded.textures[t].image.data, scene.textures[t].image.data);
  }
}

// The GLB container by hand: header, JSON chunk, binary chunk; everything embedded.
TEST(SceneGlb, FileIsBinaryGltf2WithEverythingEmbedded) {
  const fs::path path = test::scratch_dir("scene_glb_container") / "scene_with_human.glb";
  write_scene_with_humans_glb(path, textured_scene(), {tetrahedron("human", {2.f, 0.f, 0.f})});
  const std::string bytes = read_file(path);
  ASSERT_GE(bytes.size(), 20u);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), bytes.size());
  const std::uint32_t json_length = u32(12);
  EXPECT_EQ(bytes.substr(16, 4), "JSON");
  ASSERT_LE(20 + std::size_t(json_length) + 8, bytes.size());
  EXPECT_EQ(bytes.substr(20 + json_length + 4, 4), std::string("BIN\0", 4));

  const nlohmann::json json = nlohmann::json::parse(bytes.substr(20, json_length));
  EXPECT_EQ(json.at("asset").at("version"), "2.0");
  ASSERT_EQ(json.at("images").size(), 1u);
  EXPECT_EQ(json["images"][0].value("mimeType", ""), "image/png");
  EXPECT_TRUE(json["images"][0].contains("bufferView"));
  for (const char* list : {"images", "buffers"})
    for (const auto& item : json.at(list)) EXPECT_FALSE(item.contains("uri")) << list << ": " << item.dump();
  bool human = false;
  for (const auto& mesh : json.at("meshes")) human = human || mesh.value("name", "") == "human";
  EXPECT_TRUE(human);
  for (const auto& material : json.at("materials"))
    EXPECT_EQ(material.at("pbrMetallicRoughness").value("metallicFactor", 1.0), 0.0) << material.dump();
  // The textured material points at the embedded image.
  EXPECT_TRUE(json["materials"][0]["pbrMetallicRoughness"].contains("baseColorTexture"));
}

// What Assimp writes is only glTF as far as viewers are concerned if the Khronos validator says so: accessor bounds,
// buffer-view alignment, index ranges, the GLB chunks. Every kind of export: textured with vertex attributes,
// several humans, and a shipped third-party scene (whatever its importer handed over).
TEST(SceneGlb, PassesTheKhronosValidator) {
  const fs::path dir = test::scratch_dir("scene_glb_validator");
  const fs::path textured = dir / "textured_with_human.glb";
  write_scene_with_humans_glb(textured, textured_scene(), {tetrahedron("human", {2.f, 0.f, 0.f})});
  ASSERT_NO_FATAL_FAILURE(test::expect_valid_gltf(textured, dir));

  const fs::path room = dir / "room_with_humans.glb";
  write_scene_with_humans_glb(room, scene::make_builtin_room(),
                              {tetrahedron("human", {1.f, 0.5f, 0.f}), tetrahedron("human_2", {-1.f, -0.5f, 0.45f})});
  ASSERT_NO_FATAL_FAILURE(test::expect_valid_gltf(room, dir));

  // A zero-area face whose corners import without a normal (as two window frames of fzk_haus do): glTF wants
  // unit normals there too.
  Scene degenerate = textured_scene();
  const auto first = std::uint32_t(degenerate.mesh.num_vertices());
  for (int k = 0; k < 3; ++k) {
    degenerate.mesh.positions.emplace_back(3.f, 0.f, 0.f);
    degenerate.mesh.normals.emplace_back(Eigen::Vector3f::Zero());
    degenerate.mesh.colors.emplace_back(1.f, 1.f, 1.f, 1.f);
    if (!degenerate.mesh.uvs.empty()) degenerate.mesh.uvs.emplace_back(0.f, 0.f);
  }
  degenerate.mesh.faces.push_back({first, first + 1, first + 2});
  degenerate.mesh.face_material.push_back(degenerate.mesh.face_material.back());
  const fs::path zero_normals = dir / "zero_normals.glb";
  write_scene_with_humans_glb(zero_normals, degenerate, {tetrahedron("human", {2.f, 0.f, 0.f})});
  ASSERT_NO_FATAL_FAILURE(test::expect_valid_gltf(zero_normals, dir));

  const fs::path source = test::scenes_dir() / "kenney_platformer_level" / "kenney_platformer_level.glb";
  ASSERT_TRUE(fs::exists(source)) << "the shipped scene " << source << " is missing";
  const fs::path shipped = dir / "kenney_with_human.glb";
  write_scene_with_humans_glb(shipped, scene::load_scene(source), {tetrahedron("human", {0.f, 0.f, 0.f})});
  ASSERT_NO_FATAL_FAILURE(test::expect_valid_gltf(shipped, dir));
}

TEST(SceneGlb, ErrorsNameTheFile) {
  const fs::path folder = test::scratch_dir("scene_glb_errors");
  const fs::path blocker = folder / "not_a_folder";
  std::ofstream(blocker) << "a file where a folder should be";
  const fs::path unwritable = blocker / "out" / "scene_with_human.glb";
  test::expect_error([&] { write_scene_with_humans_glb(unwritable, textured_scene(), {}); },
                     {unwritable.string(), "cannot write"});

  HumanMesh broken = tetrahedron("human", {0.f, 0.f, 0.f});
  broken.faces.push_back({0, 1, 9});
  const fs::path path = folder / "broken.glb";
  test::expect_error([&] { write_scene_with_humans_glb(path, textured_scene(), {broken}); },
                     {path.string(), "human \"human\" face 4", "9"});
  EXPECT_FALSE(fs::exists(path));

  test::expect_error([&] { write_scene_with_humans_glb(path, Scene{}, {HumanMesh{}}); },
                     {path.string(), "nothing to export"});
}

TEST(SceneGlb, FacesWithoutAValidMaterialGetADefaultOne) {
  Scene scene = textured_scene();
  scene.mesh.face_material.back() = 99;
  const fs::path path = test::scratch_dir("scene_glb_default_material") / "scene.glb";
  write_scene_with_humans_glb(path, scene, {});
  const Scene loaded = scene::load_scene(path);
  ASSERT_EQ(loaded.materials.size(), 3u);
  EXPECT_EQ(loaded.materials.back().name, "default");
  EXPECT_EQ(loaded.mesh.face_material.back(), 2);
  EXPECT_EQ(loaded.mesh.num_faces(), scene.mesh.num_faces());
}

}  // namespace
}  // namespace genzi::exporting
