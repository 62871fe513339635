#include "genzi/eval/physical.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::eval {
namespace {

// psi(p) = p.z - 0.5 on [0, 1]^3: a floor at z = 0.5. Trilinear sampling reproduces a linear field exactly.
scene::SdfGrid floor_at_half() {
  scene::SdfGrid grid;
  grid.min = {0, 0, 0};
  grid.max = {1, 1, 1};
  grid.dim_x = grid.dim_y = grid.dim_z = 5;
  grid.values.resize(grid.num_voxels());
  for (int ix = 0; ix < 5; ++ix)
    for (int iy = 0; iy < 5; ++iy)
      for (int iz = 0; iz < 5; ++iz) grid.values[grid.index(ix, iy, iz)] = static_cast<float>(iz * 0.25 - 0.5);
  return grid;
}

TEST(PhysicalMetrics, CountsFreeAndPenetratingVertices) {
  const std::vector<Eigen::Vector3f> vertices{{0.5f, 0.5f, 0.9f}, {0.5f, 0.5f, 0.7f}, {0.2f, 0.3f, 0.25f},
                                              {0.5f, 0.5f, 0.5f}};
  const PhysicalMetrics m = physical_metrics(floor_at_half(), vertices);
  // psi = 0.4, 0.2, -0.25, 0: the vertex exactly on the surface counts as free (psi >= 0) and as contact.
  EXPECT_DOUBLE_EQ(m.non_collision, 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(m.contact, 1.0);
  EXPECT_NEAR(m.min_psi, -0.25, 1e-6);
  EXPECT_EQ(m.num_penetrating, 1u);
  EXPECT_EQ(m.num_vertices, 4u);
}

TEST(PhysicalMetrics, FloatingBodyHasNoContact) {
  const std::vector<Eigen::Vector3f> vertices{{0.5f, 0.5f, 0.9f}, {0.1f, 0.8f, 0.6f}};
  const PhysicalMetrics m = physical_metrics(floor_at_half(), vertices);
  EXPECT_DOUBLE_EQ(m.non_collision, 1.0);
  EXPECT_DOUBLE_EQ(m.contact, 0.0);
  EXPECT_NEAR(m.min_psi, 0.1, 1e-6);
  EXPECT_EQ(m.num_penetrating, 0u);
  // A looser threshold turns the nearest vertex (psi 0.1) into contact.
  EXPECT_DOUBLE_EQ(physical_metrics(floor_at_half(), vertices, 0.15).contact, 1.0);
}

TEST(PhysicalMetrics, RejectsEmptyOrNonFiniteInput) {
  const std::vector<Eigen::Vector3f> none;
  const std::vector<Eigen::Vector3f> nan{{0.f, std::numeric_limits<float>::quiet_NaN(), 0.f}};
  EXPECT_THROW(physical_metrics(floor_at_half(), none), genzi::Error);
  EXPECT_THROW(physical_metrics(floor_at_half(), nan), genzi::Error);
  scene::SdfGrid broken = floor_at_half();
  broken.values.pop_back();
  const std::vector<Eigen::Vector3f> one{{0.5f, 0.5f, 0.5f}};
  EXPECT_THROW(physical_metrics(broken, one), genzi::Error);
}

}  // namespace
}  // namespace genzi::eval
