#include "genzi/scene/import.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/scene/scene_info.h"
#include "scene_writers.h"
#include "test_paths.h"

namespace genzi::scene {
namespace {
namespace fs = std::filesystem;
using genzi::test::distance_to_surface;
using genzi::test::write_text;

fs::path shipped_scene(const std::string& relative) { return genzi::test::scenes_dir() / relative; }

// Total area of the triangles facing up (normal within ~25 degrees of +z) whose centroid lies within `tolerance`
// of height z: how much floor there is at that height.
double floor_area_at(const TriangleMesh& mesh, double z, double tolerance) {
  double area = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.positions[f[0]].cast<double>(), b = mesh.positions[f[1]].cast<double>(),
                          c = mesh.positions[f[2]].cast<double>();
    const Eigen::Vector3d n2 = (b - a).cross(c - a);
    const double centre = (a.z() + b.z() + c.z()) / 3;
    if (n2.norm() > 0 && n2.z() > 0.9 * n2.norm() && std::abs(centre - z) < tolerance) area += 0.5 * n2.norm();
  }
  return area;
}

// The file-frame point of INDEX.md, mapped to the world, lies on the surface.
void expect_on_surface(const Scene& scene, const Eigen::Vector3d& file_point, double tolerance_m) {
  const Eigen::Vector3d world = scene.normalization.to_world(file_point);
  EXPECT_LT(distance_to_surface(scene.mesh, world), tolerance_m)
      << "file point " << file_point.transpose() << " -> world " << world.transpose();
}

// What a loader error must say: which file.
template <class F>
void expect_error_naming(const fs::path& path, F&& load, const std::string& what) {
  try {
    load();
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, path.string()) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(ShippedScenes, WeightBenchIsCentimetresWithExternalTextures) {
  const Scene scene = load_scene(shipped_scene("weight_bench_set/scene.gltf"));
  const Normalization& n = scene.normalization;
  EXPECT_EQ(scene.format, "gltf");
  EXPECT_EQ(n.unit, "cm") << n.unit_reason;
  EXPECT_DOUBLE_EQ(n.metres_per_unit, 0.01);
  EXPECT_EQ(n.up, 'y') << n.up_reason;
  EXPECT_NE(n.unit_reason.find("1.35 m"), std::string::npos) << n.unit_reason;
  EXPECT_NEAR(scene.world_bounds.extent().z(), 1.35, 0.01);
  EXPECT_NEAR(scene.world_bounds.min.z(), 0.0, 0.01);  // floor y = 0
  EXPECT_EQ(scene.mesh.num_faces(), 13820u);

  // One material with its base colour texture (the file's other two images are metallic-roughness and normals).
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].name, "textures/Scene_-_Root_baseColor.png");
  EXPECT_EQ(scene.textures[0].image.channels, 4);
  EXPECT_GT(scene.textures[0].image.width, 0);
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.materials[0].base_color_texture, 0);
  EXPECT_TRUE(scene.materials[0].double_sided);
  ASSERT_EQ(scene.mesh.uvs.size(), scene.mesh.num_vertices());
  ASSERT_EQ(scene.mesh.normals.size(), scene.mesh.num_vertices());
  ASSERT_EQ(scene.mesh.face_material.size(), scene.mesh.num_faces());

  // INDEX.md's points (file coordinates, cm) land on the surface in the world, e.g. the back pad.
  expect_on_surface(scene, {1.5, 65.1, -50.8}, 0.03);
  expect_on_surface(scene, {1.5, 52.6, 19.1}, 0.03);
  EXPECT_TRUE(n.to_world({1.5, 65.1, -50.8}).isApprox(Eigen::Vector3d(0.015, 0.508, 0.651), 1e-9));
}

TEST(ShippedScenes, FzkHausIsMetresYUpWithGroundFloorAtZero) {
  const Scene scene = load_scene(shipped_scene("fzk_haus/fzk_haus.glb"));
  const Normalization& n = scene.normalization;
  EXPECT_EQ(scene.format, "glb");
  EXPECT_EQ(n.unit, "m") << n.unit_reason;
  EXPECT_EQ(n.up, 'y') << n.up_reason;
  EXPECT_EQ(scene.mesh.num_faces(), 35906u);
  EXPECT_GT(scene.materials.size(), 100u);  // IFC material colours, one per face group
  EXPECT_TRUE(scene.textures.empty());
  // The file's baseColorFactor, linear; doubleSided is absent, so false (glTF's default).
  const auto pine = std::find_if(scene.materials.begin(), scene.materials.end(),
                                 [](const Material& m) { return m.name == "Kiefer,glänzend"; });
  ASSERT_NE(pine, scene.materials.end());
  EXPECT_TRUE(pine->base_color.isApprox(Eigen::Vector4f(0.5782925f, 0.4521218f, 0.2714763f, 1.f), 1e-6f));
  EXPECT_FALSE(pine->double_sided);
  EXPECT_EQ(pine->base_color_texture, -1);
  for (std::int32_t m : scene.mesh.face_material) ASSERT_LT(std::size_t(m), scene.materials.size());

  // The bed point maps by (x, y, z) -> (x, -z, y) and lies on the bed.
  const Eigen::Vector3d bed = n.to_world({8.67, 0.50, -7.67});
  EXPECT_TRUE(bed.isApprox(Eigen::Vector3d(8.67, 7.67, 0.50), 1e-12)) << bed.transpose();
  EXPECT_TRUE(n.to_file(bed).isApprox(Eigen::Vector3d(8.67, 0.50, -7.67), 1e-12));
  expect_on_surface(scene, {8.67, 0.50, -7.67}, 0.05);
  expect_on_surface(scene, {10.84, 0.42, -2.53}, 0.05);  // armchair
  expect_on_surface(scene, {7.40, 1.06, -2.55}, 0.05);   // a stair tread

  // The ground floor is at world z = 0 and the upper floor at 2.70: both carry tens of square metres of floor.
  EXPECT_GT(floor_area_at(scene.mesh, 0.0, 0.03), 50.0);
  EXPECT_GT(floor_area_at(scene.mesh, 2.70, 0.03), 20.0);
}

TEST(ShippedScenes, TempleAndKenneyAreMetres) {
  const Scene temple = load_scene(shipped_scene("japanese_temple/japanese_temple.glb"));
  EXPECT_EQ(temple.normalization.unit, "m") << temple.normalization.unit_reason;
  EXPECT_EQ(temple.normalization.up, 'y');
  EXPECT_NEAR(temple.world_bounds.extent().z(), 37.38, 0.01);
  EXPECT_GT(floor_area_at(temple.mesh, 2.2, 0.03), 100.0);  // the platform, +-9.5 m in x and z
  expect_on_surface(temple, {0, 2.2, 8.0}, 0.05);

  const Scene kenney = load_scene(shipped_scene("kenney_platformer_level/kenney_platformer_level.glb"));
  EXPECT_EQ(kenney.normalization.unit, "m") << kenney.normalization.unit_reason;
  EXPECT_EQ(kenney.normalization.up, 'y');
  // All eight materials share one image, models/Textures/colormap.png: it is loaded once.
  ASSERT_EQ(kenney.textures.size(), 1u);
  EXPECT_EQ(kenney.textures[0].name, "models/Textures/colormap.png");
  EXPECT_FALSE(kenney.textures[0].image.empty());
  for (const Material& m : kenney.materials) EXPECT_EQ(m.base_color_texture, 0) << m.name;
  EXPECT_EQ(kenney.mesh.uvs.size(), kenney.mesh.num_vertices());
  expect_on_surface(kenney, {0, 0.50, 0}, 0.05);         // start platform
  expect_on_surface(kenney, {-3.12, 2.98, -0.09}, 0.05);  // brick block top
}

TEST(ShippedScenes, OptionsOverrideTheConvention) {
  const fs::path path = shipped_scene("fzk_haus/fzk_haus.glb");
  const Scene as_cm = load_scene(path, {.unit = "cm", .up = "z"});
  EXPECT_EQ(as_cm.normalization.unit, "cm");
  EXPECT_EQ(as_cm.normalization.up, 'z');
  EXPECT_NE(as_cm.normalization.unit_reason.find("given"), std::string::npos);
  EXPECT_TRUE(as_cm.normalization.file_to_world.isApprox(Eigen::Vector4d(0.01, 0.01, 0.01, 1).asDiagonal().toDenseMatrix()));
  EXPECT_TRUE(as_cm.world_bounds.max.isApprox(as_cm.file_bounds.max * 0.01, 1e-6));

  // Bad options are the caller's fault, not the file's: the error names the option.
  for (const ImportOptions& bad : {ImportOptions{.unit = "furlong"}, ImportOptions{.up = "x"}}) {
    try {
      load_scene(path, bad);
      ADD_FAILURE();
    } catch (const Error& e) {
      EXPECT_EQ(e.context().field, bad.unit == "auto" ? "up" : "unit");
      EXPECT_NE(e.context().value.find(bad.unit == "auto" ? bad.up : bad.unit), std::string::npos);
    }
  }
}

TEST(ShippedScenes, InfoJsonDescribesTheNormalisation) {
  const Scene scene = load_scene(shipped_scene("weight_bench_set/scene.gltf"));
  const nlohmann::json info = scene_info_json(scene);
  EXPECT_EQ(info["format"], "gltf");
  EXPECT_EQ(info["triangles"], 13820);
  EXPECT_EQ(info["vertices"], scene.mesh.num_vertices());
  EXPECT_EQ(info["materials"], 1);
  EXPECT_EQ(info["textures"], 1);
  EXPECT_EQ(info["unit"], "cm");
  EXPECT_EQ(info["up"], "y");
  EXPECT_EQ(info["metres_per_unit"], 0.01);
  EXPECT_FALSE(info["unit_reason"].get<std::string>().empty());
  EXPECT_FALSE(info["up_reason"].get<std::string>().empty());
  // Row-major: row 1 of (x, y, z) -> 0.01 * (x, -z, y) is (0, 0, -0.01, 0).
  const std::vector<double> row1 = info["file_to_world"][1];
  EXPECT_EQ(row1, (std::vector<double>{0, 0, -0.01, 0}));
  const std::vector<double> world_max = info["world_bounds"]["max"];
  EXPECT_NEAR(world_max[2], scene.world_bounds.max.z(), 1e-12);
  const std::vector<double> extent = info["world_extent"];
  EXPECT_NEAR(extent[2], 1.35, 0.01);
  const std::vector<double> file_min = info["file_bounds"]["min"];
  EXPECT_NEAR(file_min[1], scene.file_bounds.min.y(), 1e-12);
  EXPECT_NE(scene_info_text(scene).find("cm"), std::string::npos);
}

TEST(WrittenScenes, ObjWithMtlTexturesAndMissingTexture) {
  const fs::path dir = genzi::test::scratch_dir("import-obj");
  write_image(dir / "tex.png", genzi::test::checker_texture());
  // A 2 x 2 m floor in the xz plane facing +y (an OBJ exporter's y-up), two materials, one textured.
  write_text(dir / "room.mtl",
             "newmtl textured\nKd 0.5 0.25 1\nd 0.5\nmap_Kd tex.png\n"
             "newmtl plain\nKd 0.2 0.4 0.6\n"
             "newmtl lost\nKd 1 1 1\nmap_Kd textures\\missing.png\n");
  write_text(dir / "room.obj",
             "mtllib room.mtl\n"
             "v 0 0 0\nv 2 0 0\nv 2 0 -2\nv 0 0 -2\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "usemtl textured\nf 1/1 2/2 3/3\n"
             "usemtl plain\nf 1/1 3/3 4/4\n"
             "usemtl lost\nf 1/1 2/2 4/4\n");
  const Scene scene = load_scene(dir / "room.obj");
  EXPECT_EQ(scene.format, "obj");
  EXPECT_EQ(scene.normalization.up, 'y') << scene.normalization.up_reason;
  EXPECT_NE(scene.normalization.up_reason.find("guessed"), std::string::npos);
  EXPECT_EQ(scene.mesh.num_faces(), 3u);

  ASSERT_EQ(scene.textures.size(), 1u);  // tex.png once; missing.png warned about and skipped
  EXPECT_EQ(scene.textures[0].name, "tex.png");
  EXPECT_EQ(scene.textures[0].image.data, genzi::test::checker_texture().data);

  auto material_named = [&](const std::string& name) -> const Material& {
    for (const Material& m : scene.materials)
      if (m.name == name) return m;
    throw std::runtime_error("no material " + name);
  };
  const Material& textured = material_named("textured");
  EXPECT_EQ(textured.base_color_texture, 0);
  EXPECT_TRUE(textured.base_color.isApprox(Eigen::Vector4f(0.5f, 0.25f, 1.f, 0.5f)));
  EXPECT_EQ(material_named("plain").base_color_texture, -1);
  EXPECT_TRUE(material_named("plain").base_color.head<3>().isApprox(Eigen::Vector3f(0.2f, 0.4f, 0.6f)));
  EXPECT_EQ(material_named("lost").base_color_texture, -1);

  // Faces keep their materials, in file order.
  ASSERT_EQ(scene.mesh.face_material.size(), 3u);
  EXPECT_EQ(scene.materials[scene.mesh.face_material[0]].name, "textured");
  EXPECT_EQ(scene.materials[scene.mesh.face_material[1]].name, "plain");
  EXPECT_EQ(scene.materials[scene.mesh.face_material[2]].name, "lost");

  // UVs are v-down: OBJ's vt (u, v) becomes (u, 1 - v). The first face's corners are vt 1, 2, 3 in file order.
  ASSERT_EQ(scene.mesh.uvs.size(), scene.mesh.num_vertices());
  const auto& f0 = scene.mesh.faces[0];
  EXPECT_TRUE(scene.mesh.uvs[f0[0]].isApprox(Eigen::Vector2f(0, 1)));
  EXPECT_TRUE(scene.mesh.uvs[f0[1]].isApprox(Eigen::Vector2f(1, 1)));
  EXPECT_TRUE(scene.mesh.uvs[f0[2]].isApprox(Eigen::Vector2f(1, 0)));
  // The floor faces +z in the world and spans 2 x 2 m (metres assumed: it is 0 m tall, too flat to judge).
  EXPECT_EQ(scene.normalization.unit, "m");
  EXPECT_NEAR(scene.world_bounds.extent().x(), 2, 1e-6);
  EXPECT_NEAR(scene.world_bounds.extent().y(), 2, 1e-6);
  ASSERT_EQ(scene.mesh.normals.size(), scene.mesh.num_vertices());
  for (const auto& n : scene.mesh.normals) EXPECT_NEAR(n.z(), 1, 1e-5);
}

TEST(WrittenScenes, AsciiPlyKeepsVertexOrderAndLinearisesColours) {
  const fs::path dir = genzi::test::scratch_dir("import-ply");
  write_text(dir / "scan.ply",
             "ply\nformat ascii 1.0\n"
             "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
             "property uchar red\nproperty uchar green\nproperty uchar blue\n"
             "element face 3\nproperty list uchar int vertex_indices\nend_header\n"
             "0 0 0 255 0 0\n3 0 0 0 128 0\n3 4 0 0 0 255\n0 4 0 255 255 255\n0 4 2.5 0 0 0\n"
             "3 0 1 2\n3 0 2 3\n3 3 2 4\n");
  const Scene scene = load_scene(dir / "scan.ply");
  EXPECT_EQ(scene.format, "ply");
  // A floor seen from above plus one wall, one-sided: a scan of a z-up room.
  EXPECT_EQ(scene.normalization.up, 'z') << scene.normalization.up_reason;
  EXPECT_EQ(scene.normalization.unit, "m") << scene.normalization.unit_reason;
  ASSERT_EQ(scene.mesh.num_vertices(), 5u);
  EXPECT_TRUE(scene.mesh.positions[1].isApprox(Eigen::Vector3f(3, 0, 0)));
  EXPECT_TRUE(scene.mesh.positions[4].isApprox(Eigen::Vector3f(0, 4, 2.5f)));
  ASSERT_EQ(scene.mesh.faces.size(), 3u);
  EXPECT_EQ(scene.mesh.faces[2], (std::array<std::uint32_t, 3>{3, 2, 4}));
  ASSERT_EQ(scene.mesh.colors.size(), 5u);
  EXPECT_TRUE(scene.mesh.colors[0].isApprox(Eigen::Vector4f(1, 0, 0, 1)));
  // 8-bit PLY colours are sRGB: 128 -> 0.2158 linear.
  EXPECT_NEAR(scene.mesh.colors[1].y(), 0.2158f, 1e-3);
  EXPECT_TRUE(scene.mesh.uvs.empty());
}

TEST(WrittenScenes, GltfWithEmbeddedTextureNodesAndVertexColours) {
  const fs::path dir = genzi::test::scratch_dir("import-gltf");
  write_text(dir / "embedded.gltf", genzi::test::embedded_gltf(dir));
  const Scene scene = load_scene(dir / "embedded.gltf");
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].name, "*0");
  EXPECT_EQ(scene.textures[0].image.data, genzi::test::checker_texture().data);
  ASSERT_EQ(scene.materials.size(), 1u);
  const Material& m = scene.materials[0];
  EXPECT_EQ(m.name, "painted");
  EXPECT_TRUE(m.base_color.isApprox(Eigen::Vector4f(0.5f, 0.25f, 1.f, 0.8f)));
  EXPECT_EQ(m.base_color_texture, 0);
  EXPECT_FALSE(m.double_sided);

  // Two instances of one triangle: node 0 scales by 2 and moves by (1,2,3); node 1 mirrors x.
  ASSERT_EQ(scene.mesh.num_faces(), 2u);
  ASSERT_EQ(scene.mesh.num_vertices(), 6u);
  const Normalization& n = scene.normalization;
  EXPECT_TRUE(scene.mesh.positions[1].cast<double>().isApprox(n.to_world({3, 2, 3}), 1e-6));
  EXPECT_TRUE(scene.mesh.positions[4].cast<double>().isApprox(n.to_world({-1, 0, 0}), 1e-6));
  // Colours (linear by glTF's spec) and UVs (v-down, glTF's own convention) come through unchanged.
  ASSERT_EQ(scene.mesh.colors.size(), 6u);
  EXPECT_TRUE(scene.mesh.colors[1].isApprox(Eigen::Vector4f(0, 1, 0, 1)));
  EXPECT_TRUE(scene.mesh.colors[5].isApprox(Eigen::Vector4f(0, 0, 1, 1)));
  ASSERT_EQ(scene.mesh.uvs.size(), 6u);
  EXPECT_TRUE(scene.mesh.uvs[2].isApprox(Eigen::Vector2f(0, 1)));
  // The mirrored instance keeps its front face: winding and vertex normals agree on both.
  ASSERT_EQ(scene.mesh.normals.size(), 6u);
  for (const auto& f : scene.mesh.faces) {
    const Eigen::Vector3f geometric = (scene.mesh.positions[f[1]] - scene.mesh.positions[f[0]])
                                          .cross(scene.mesh.positions[f[2]] - scene.mesh.positions[f[0]]);
    EXPECT_GT(geometric.dot(scene.mesh.normals[f[0]]), 0);
  }
}

TEST(WrittenScenes, AsciiFbxUnitAndUpAxisFromItsMetadata) {
  const fs::path dir = genzi::test::scratch_dir("import-fbx");
  write_text(dir / "box.fbx", genzi::test::ascii_fbx_box(1.0));
  const Scene scene = load_scene(dir / "box.fbx");
  EXPECT_EQ(scene.format, "fbx");
  EXPECT_EQ(scene.normalization.unit, "cm") << scene.normalization.unit_reason;
  EXPECT_NE(scene.normalization.unit_reason.find("UnitScaleFactor"), std::string::npos);
  EXPECT_EQ(scene.normalization.up, 'z') << scene.normalization.up_reason;
  EXPECT_NE(scene.normalization.up_reason.find("UpAxis"), std::string::npos);
  EXPECT_EQ(scene.mesh.num_faces(), 12u);  // six quads, triangulated
  EXPECT_TRUE(scene.world_bounds.max.isApprox(Eigen::Vector3d(1, 1, 0.45), 1e-6));
  ASSERT_FALSE(scene.materials.empty());
  EXPECT_TRUE(scene.materials[scene.mesh.face_material[0]].base_color.head<3>().isApprox(Eigen::Vector3f(1, 0, 0)));

  write_text(dir / "box_m.fbx", genzi::test::ascii_fbx_box(100.0));
  const Scene metres = load_scene(dir / "box_m.fbx");
  EXPECT_EQ(metres.normalization.unit, "m") << metres.normalization.unit_reason;  // 45 m tall: still plausible
  write_text(dir / "box_in.fbx", genzi::test::ascii_fbx_box(2.54));
  const Scene inches = load_scene(dir / "box_in.fbx");
  EXPECT_EQ(inches.normalization.unit, "in") << inches.normalization.unit_reason;  // 1.14 m tall: kept
}

TEST(BadInput, EveryErrorNamesTheFile) {
  const fs::path dir = genzi::test::scratch_dir("import-bad");
  const fs::path missing = dir / "missing.glb";
  expect_error_naming(missing, [&] { load_scene(missing); }, "not found");

  const std::string glb = read_file(shipped_scene("fzk_haus/fzk_haus.glb"));
  const fs::path truncated = dir / "truncated.glb";
  write_text(truncated, std::string_view(glb).substr(0, glb.size() / 2));
  expect_error_naming(truncated, [&] { load_scene(truncated); }, "cannot import");

  std::mt19937 rng(7);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  const fs::path random = dir / "random.glb";
  write_text(random, noise);
  expect_error_naming(random, [&] { load_scene(random); }, "cannot import");

  const fs::path empty = dir / "empty.obj";
  write_text(empty, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  expect_error_naming(empty, [&] { load_scene(empty); }, "no");

  const fs::path points = dir / "points.ply";
  write_text(points, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                     "end_header\n0 0 0\n1 0 0\n0 1 0\n");
  expect_error_naming(points, [&] { load_scene(points); }, "no");

  const fs::path nan = dir / "nan.obj";
  write_text(nan, "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_error_naming(nan, [&] { load_scene(nan); }, "finite");

  const fs::path degenerate = dir / "degenerate.obj";
  write_text(degenerate, "v 1 1 1\nv 1 1 1\nv 2 2 2\nf 1 2 3\nf 1 3 2\n");
  expect_error_naming(degenerate, [&] { load_scene(degenerate); }, "degenerate");

  expect_error_naming(dir, [&] { load_scene(dir); }, "not a regular file");
}

}  // namespace
}  // namespace genzi::scene
