#include "genzi/scene/inside_test.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "genzi/core/error.h"
#include "test_shapes.h"

namespace genzi::scene {
namespace {

using Eigen::Vector3f;

TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh out = a;
  const auto offset = static_cast<std::uint32_t>(a.positions.size());
  out.positions.insert(out.positions.end(), b.positions.begin(), b.positions.end());
  for (auto f : b.faces) out.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  return out;
}

// Every triangle with its own three vertices, as exporters that split at every seam produce.
TriangleMesh unweld(const TriangleMesh& mesh) {
  TriangleMesh out;
  for (const auto& f : mesh.faces) {
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (auto v : f) out.positions.push_back(mesh.positions[v]);
    out.faces.push_back({base, base + 1, base + 2});
  }
  return out;
}

TEST(InsideTest, ClosedFlippedOpenUnweldedAndDoubleSidedBoxes) {
  const TriangleMesh box = test::make_box({-0.5f, -0.4f, 0.f}, {0.5f, 0.4f, 0.7f});
  const TriangleMesh flipped = test::flip_winding(box);
  const TriangleMesh open = test::make_box({-0.5f, -0.4f, 0.f}, {0.5f, 0.4f, 0.7f}, /*open_top=*/true);
  const TriangleMesh loose = unweld(box);
  const TriangleMesh double_sided = concatenate(box, flipped);
  const std::vector<Vector3f> inside_points = {{0.f, 0.f, 0.35f}, {0.45f, 0.35f, 0.05f}, {-0.3f, 0.1f, 0.6f}};
  const std::vector<Vector3f> outside_points = {{0.f, 0.f, 0.75f}, {0.6f, 0.f, 0.3f}, {0.f, -0.5f, 0.3f},
                                                {0.7f, 0.7f, 0.9f}, {0.f, 0.f, -0.2f}};
  for (const TriangleMesh* mesh : {&box, &flipped, &open, &loose, &double_sided}) {
    const RayIndex index(*mesh);
    const InsideTest test(index);
    for (const auto& p : inside_points) EXPECT_TRUE(test.inside(p)) << p.transpose();
    for (const auto& p : outside_points) EXPECT_FALSE(test.inside(p)) << p.transpose();
    EXPECT_TRUE(is_inside(index, inside_points[0]));
  }
}

TEST(InsideTest, OverlappingSolidsStaySolidWhetherOneMeshOrTwo) {
  const TriangleMesh a = test::make_box({0.f, 0.f, 0.f}, {1.f, 1.f, 1.f});
  const TriangleMesh b = test::make_box({0.6f, 0.25f, 0.15f}, {1.5f, 1.2f, 1.1f});
  const TriangleMesh merged = concatenate(a, test::flip_winding(b));
  const std::vector<Vector3f> inside_points = {{0.3f, 0.5f, 0.5f}, {0.8f, 0.6f, 0.5f}, {1.3f, 0.9f, 0.9f}};
  const std::vector<Vector3f> outside_points = {{0.3f, 1.1f, 0.5f}, {1.3f, 0.1f, 0.5f}, {1.6f, 0.6f, 0.6f}};

  const RayIndex one_mesh(merged);
  const std::array<const TriangleMesh*, 2> parts{&a, &b};
  const RayIndex two_meshes(parts);
  for (const RayIndex* index : {&one_mesh, &two_meshes}) {
    const InsideTest test(*index);
    std::vector<std::uint8_t> inside(inside_points.size());
    test.inside(inside_points, inside);
    for (std::size_t i = 0; i < inside.size(); ++i) EXPECT_EQ(inside[i], 1) << inside_points[i].transpose();
    for (const auto& p : outside_points) EXPECT_FALSE(test.inside(p)) << p.transpose();
  }
}

TEST(InsideTest, OpenStairsAreSolidBelowTheirTreadsByTheirWinding) {
  // Three 0.3 m deep, 0.2 m high steps on a ground plane of their own: below a tread only the tread above and
  // the riser ahead are crossed (2 parity votes), both left through their front faces.
  const TriangleMesh stairs = test::make_open_stairs(3, 1.f, 0.3f, 0.2f);
  const TriangleMesh scene = concatenate(stairs, test::make_quad(3.f));
  for (const TriangleMesh* mesh : {&stairs, &scene}) {
    const RayIndex index(*mesh);
    const InsideTest test(index);
    for (const Vector3f& solid : {Vector3f(0.5f, 0.15f, 0.1f), Vector3f(0.5f, 0.45f, 0.3f), Vector3f(0.5f, 0.75f, 0.5f),
                                  Vector3f(0.1f, 0.8f, 0.1f)}) {
      EXPECT_TRUE(test.inside(solid)) << solid.transpose();
    }
    for (const Vector3f& air : {Vector3f(0.5f, 0.15f, 0.3f), Vector3f(0.5f, 0.45f, 0.5f), Vector3f(0.5f, -0.2f, 0.1f),
                                Vector3f(0.5f, 1.2f, 0.3f), Vector3f(0.5f, 0.75f, 0.7f), Vector3f(1.3f, 0.45f, 0.3f)}) {
      EXPECT_FALSE(test.inside(air)) << air.transpose();
    }
  }
  // Wound the other way, the winding decides, not the shape: the stairs are air below their treads, and the
  // stated failure of the rule, solid on the side their front faces point to (above a tread and before the next
  // riser). By parity alone neither side is solid.
  const TriangleMesh flipped = test::flip_winding(stairs);
  const RayIndex flipped_index(flipped);
  EXPECT_FALSE(InsideTest(flipped_index).inside({0.5f, 0.45f, 0.3f}));
  EXPECT_TRUE(InsideTest(flipped_index).inside({0.5f, 0.45f, 0.5f}));
  EXPECT_FALSE(InsideTest(flipped_index, default_sign_reach, /*winding=*/false).inside({0.5f, 0.45f, 0.5f}));
  const RayIndex stairs_index(stairs);
  EXPECT_FALSE(is_inside(stairs_index, {0.5f, 0.45f, 0.3f}, default_sign_reach, /*winding=*/false));
}

TEST(InsideTest, RoomAirIsFreeAndFurnitureInItIsSolid) {
  // A closed single-sheet room seen from inside (inward winding), 5 x 4 x 2.6 m, with a table-sized block.
  const TriangleMesh room = test::flip_winding(test::make_box({0.f, 0.f, 0.f}, {5.f, 4.f, 2.6f}));
  const TriangleMesh block = test::make_box({1.f, 1.f, 0.f}, {2.6f, 1.9f, 0.75f});
  const TriangleMesh scene = concatenate(room, block);
  const RayIndex index(scene);
  const InsideTest test(index);
  for (const Vector3f& air : {Vector3f(2.5f, 2.f, 1.3f), Vector3f(0.3f, 0.3f, 0.3f), Vector3f(4.7f, 3.7f, 2.3f),
                              Vector3f(0.5f, 2.f, 1.3f), Vector3f(1.5f, 1.5f, 0.85f)}) {
    EXPECT_FALSE(test.inside(air)) << air.transpose();
  }
  EXPECT_TRUE(test.inside({1.5f, 1.5f, 0.4f}));
  EXPECT_TRUE(test.inside({2.5f, 1.8f, 0.7f}));
  // Beyond the walls the room is outside too (no piece gets 4 votes).
  EXPECT_FALSE(test.inside({5.3f, 2.f, 1.3f}));
  EXPECT_THROW(InsideTest(index, 0.f), Error);
}

}  // namespace
}  // namespace genzi::scene
