#include "genzi/scene/normalize.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "genzi/core/error.h"
#include "genzi/scene/import.h"
#include "test_paths.h"

namespace genzi::scene {
namespace {

const FormatConvention gltf{.unit = "m", .unit_source = "glTF 2.0 specifies metres", .up = 'y', .up_source = "spec"};
const FormatConvention none{};

// A closed axis-aligned box from the origin to `size`, outward winding.
TriangleMesh box(const Eigen::Vector3f& size) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back(i & 1 ? size.x() : 0, i & 2 ? size.y() : 0, i & 4 ? size.z() : 0);
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// The same surface with +z up turned into +y up: (x, y, z) -> (x, z, -y), the inverse of the y-up import map.
TriangleMesh as_y_up(TriangleMesh mesh) {
  for (Eigen::Vector3f& p : mesh.positions) p = Eigen::Vector3f(p.x(), p.z(), -p.y());
  return mesh;
}

TEST(Normalize, FileToWorldIsAProperRotationTimesScale) {
  const Eigen::Matrix4d y_up = file_to_world_matrix('y', 0.01);
  Eigen::Matrix4d expected;
  expected << 0.01, 0, 0, 0, 0, 0, -0.01, 0, 0, 0.01, 0, 0, 0, 0, 0, 1;
  EXPECT_EQ(y_up, expected);  // exact zeros, no 6e-17 from cos(pi/2)
  EXPECT_GT((y_up.topLeftCorner<3, 3>().determinant()), 0);
  EXPECT_EQ(file_to_world_matrix('z', 2.0), Eigen::Vector4d(2, 2, 2, 1).asDiagonal().toDenseMatrix());
  EXPECT_THROW(file_to_world_matrix('x', 1.0), Error);

  Normalization n;
  n.file_to_world = file_to_world_matrix('y', 0.0254);
  const Eigen::Vector3d p(10, 20, -30);
  EXPECT_TRUE(n.to_world(p).isApprox(Eigen::Vector3d(0.254, 0.762, 0.508)));
  EXPECT_TRUE(n.to_file(n.to_world(p)).isApprox(p));

  EXPECT_DOUBLE_EQ(metres_per_unit("in"), 0.0254);
  try {
    metres_per_unit("ft", "--unit");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().field, "--unit");
    EXPECT_EQ(e.context().value, "'ft'");
  }
}

TEST(Normalize, UnitHeuristicOnHeights) {
  struct Case {
    double height, width;
    FormatConvention convention;
    const char* unit;
  };
  const FormatConvention fbx_inches{.unit = "in", .unit_source = "UnitScaleFactor 2.54"};
  const Case cases[] = {
      {1.35, 2.0, gltf, "m"},       // furniture in metres
      {37.38, 23.4, gltf, "m"},     // the temple: tall but plausible
      {135, 196, gltf, "cm"},       // the weight bench, cm in a glTF
      {270, 500, gltf, "cm"},       // a room in cm
      {800, 1200, gltf, "cm"},      // a house in cm (8 m, nearer 3 m than 0.8 m)
      {2700, 5000, gltf, "mm"},     // a room in mm
      {80000, 90000, gltf, "m"},    // 80 km: implausible under every unit, the format's unit is kept
      {0.5, 1000, gltf, "m"},       // too flat to judge
      {53, 80, fbx_inches, "in"},   // 1.35 m in inches: the file's own unit is kept
      {250, 400, none, "cm"},       // no unit: metres assumed, 250 m is too tall
      {0.1, 0.2, none, "m"},        // small object: nothing larger than metres to choose
  };
  for (const Case& c : cases) {
    const UnitChoice choice = choose_unit(c.height, c.width, c.convention);
    EXPECT_EQ(choice.unit, c.unit) << c.height << ": " << choice.reason;
    EXPECT_DOUBLE_EQ(choice.metres_per_unit, metres_per_unit(choice.unit));
    EXPECT_FALSE(choice.reason.empty());
  }
  EXPECT_NE(choose_unit(135, 196, gltf).reason.find("135 m"), std::string::npos);
  EXPECT_NE(choose_unit(250, 400, none).reason.find("metres assumed"), std::string::npos);
}

TEST(Normalize, UpGuessOnSyntheticSurfaces) {
  // An open scan of a z-up room corner: floor seen from above and two walls seen from inside, no undersides.
  TriangleMesh scan;
  scan.positions = {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}, {0, 0, 2.5f}, {4, 0, 2.5f}, {0, 3, 2.5f}};
  scan.faces = {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 1}, {0, 3, 6}, {0, 6, 4}};
  const UpChoice z = guess_up_axis(scan, 'y', "fallback");
  EXPECT_EQ(z.up, 'z') << z.reason;
  EXPECT_NE(z.reason.find("open"), std::string::npos) << z.reason;
  EXPECT_EQ(guess_up_axis(as_y_up(scan), 'z', "fallback").up, 'y');

  // A closed flat slab (a table top): most surface faces along the up axis.
  EXPECT_EQ(guess_up_axis(box({2, 1, 0.1f}), 'y', "fallback").up, 'z');
  EXPECT_EQ(guess_up_axis(as_y_up(box({2, 1, 0.1f})), 'z', "fallback").up, 'y');

  // A cube tells nothing: the format's usual axis, and the reason says so.
  const UpChoice cube = guess_up_axis(box({1, 1, 1}), 'y', "what OBJ exporters usually write");
  EXPECT_EQ(cube.up, 'y');
  EXPECT_NE(cube.reason.find("what OBJ exporters usually write"), std::string::npos) << cube.reason;
}

TEST(Normalize, UpGuessOnTheShippedScenesInBothOrientations) {
  // Each shipped scene, without its glTF convention: as imported (+z up) and turned back to +y up.
  for (const char* file : {"fzk_haus/fzk_haus.glb", "weight_bench_set/scene.gltf", "japanese_temple/japanese_temple.glb",
                           "kenney_platformer_level/kenney_platformer_level.glb"}) {
    const Scene scene = load_scene(genzi::test::scenes_dir() / file);
    const UpChoice z_up = guess_up_axis(scene.mesh, 'x', "no fallback expected");
    EXPECT_EQ(z_up.up, 'z') << file << ": " << z_up.reason;
    const UpChoice y_up = guess_up_axis(as_y_up(scene.mesh), 'x', "no fallback expected");
    EXPECT_EQ(y_up.up, 'y') << file << ": " << y_up.reason;
  }
}

TEST(Normalize, ChooseNormalizationHonoursRequestsAndConventions) {
  TriangleMesh bench_like = box({196, 135, 191});  // y-up, cm-sized
  const Normalization automatic = choose_normalization(bench_like, gltf, "auto", "auto");
  EXPECT_EQ(automatic.up, 'y');
  EXPECT_EQ(automatic.up_reason, "spec");
  EXPECT_EQ(automatic.unit, "cm");
  EXPECT_EQ(automatic.file_to_world, file_to_world_matrix('y', 0.01));

  const Normalization given = choose_normalization(bench_like, gltf, "mm", "z");
  EXPECT_EQ(given.up, 'z');
  EXPECT_EQ(given.unit, "mm");
  EXPECT_NE(given.unit_reason.find("given"), std::string::npos);
  EXPECT_NE(given.up_reason.find("given"), std::string::npos);
  EXPECT_NE(given.unit_reason.find("0.191 m"), std::string::npos) << given.unit_reason;  // z is the height now

  // No convention: the up axis is guessed (a flat slab lying in xz is +y up) and the unit judged on that axis.
  const Normalization guessed = choose_normalization(box({300, 10, 200}), none, "auto", "auto");
  EXPECT_EQ(guessed.up, 'y') << guessed.up_reason;
  EXPECT_NE(guessed.up_reason.find("guessed"), std::string::npos);

  EXPECT_THROW(choose_normalization(bench_like, gltf, "km", "auto"), Error);
  EXPECT_THROW(choose_normalization(bench_like, gltf, "auto", "-y"), Error);
}

TEST(Normalize, ApplyMovesPositionsAndTurnsNormals) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {100, 0, 0}, {0, 0, -100}};
  mesh.normals = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  Normalization n;
  n.metres_per_unit = 0.01;
  n.file_to_world = file_to_world_matrix('y', 0.01);
  apply(n, mesh);
  EXPECT_TRUE(mesh.positions[1].isApprox(Eigen::Vector3f(1, 0, 0)));
  EXPECT_TRUE(mesh.positions[2].isApprox(Eigen::Vector3f(0, 1, 0)));
  EXPECT_TRUE(mesh.normals[0].isApprox(Eigen::Vector3f(0, 0, 1)));
  // The winding still agrees with the normal.
  const Eigen::Vector3f geometric = (mesh.positions[1] - mesh.positions[0]).cross(mesh.positions[2] - mesh.positions[0]);
  EXPECT_GT(geometric.dot(mesh.normals[0]), 0);
  EXPECT_EQ(mesh.faces[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
}

}  // namespace
}  // namespace genzi::scene
