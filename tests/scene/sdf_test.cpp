#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <random>

#include "genzi/core/error.h"
#include "genzi/scene/inside_test.h"
#include "genzi/scene/sdf.h"
#include "genzi/scene/sdf_build.h"
#include "test_shapes.h"

namespace genzi::scene {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

double box_sdf(const Vector3d& p, const Vector3d& lo, const Vector3d& hi) {
  const Vector3d center = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const Vector3d q = (p - center).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

struct Errors {
  double band = 0, far = 0;  // worst |built - analytic| within 3 voxels of the surface / beyond
  double below = 0;          // worst amount by which |built| falls short of |analytic| (upper-bound check)
  int wrong_sign = 0;        // nodes more than one voxel from the surface with the wrong sign
};

Errors compare(const SdfGrid& grid, const std::function<double(const Vector3d&)>& analytic, double voxel) {
  Errors e;
  for (int i = 0; i < grid.dim_x; ++i) {
    for (int j = 0; j < grid.dim_y; ++j) {
      for (int k = 0; k < grid.dim_z; ++k) {
        const double expected = analytic(grid.node(i, j, k));
        const double got = grid.at(i, j, k);
        double& worst = std::abs(expected) <= 3 * voxel ? e.band : e.far;
        worst = std::max(worst, std::abs(got - expected));
        e.below = std::max(e.below, std::abs(expected) - std::abs(got));
        // Zero is on a surface (for overlapping solids, also on faces inside the union).
        if (std::abs(expected) > voxel && (expected < 0 ? got > 0 : got < 0)) ++e.wrong_sign;
      }
    }
  }
  return e;
}

TEST(SdfBuild, SphereAndBoxMatchAnalyticDistances) {
  const double voxel = 0.04;
  {
    // 96 x 192 facets: the polygon stays within 0.2 mm of the true sphere.
    const TriangleMesh sphere = test::make_sphere({0.1f, -0.05f, 0.f}, 0.5f, 96, 192);
    const RayIndex index(sphere);
    const SdfGrid grid = build_sdf(index, {0, 0, 0}, {1.6, 1.6, 1.6}, voxel);
    ASSERT_EQ(grid.dim_x, 41);
    ASSERT_EQ(grid.num_voxels(), 41u * 41u * 41u);
    EXPECT_NEAR((grid.max - grid.min).x(), 1.6, 1e-12);
    const Errors e = compare(grid, [](const Vector3d& p) { return (p - Vector3d(0.1, -0.05, 0)).norm() - 0.5; }, voxel);
    EXPECT_LT(e.band, 5e-4);
    // Far values are distances to real triangles: upper bounds (up to the facets' 0.13 mm inset), and within
    // 0.1 voxel of the truth (measured: 0.085 voxel, deep inside where every direction is nearly closest).
    EXPECT_LT(e.far, 0.1 * voxel);
    EXPECT_LT(e.below, 2e-4);
    EXPECT_EQ(e.wrong_sign, 0);
  }
  {
    const Vector3d lo(-0.3, -0.25, -0.2), hi(0.35, 0.25, 0.2);
    const TriangleMesh box = test::make_box(lo.cast<float>(), hi.cast<float>());
    const RayIndex index(box);
    const SdfGrid grid = build_sdf(index, {0.02, 0, 0}, {1.4, 1.2, 1.0}, voxel);
    const Errors e = compare(grid, [&](const Vector3d& p) { return box_sdf(p, lo, hi); }, voxel);
    EXPECT_LT(e.band, 1e-5);
    EXPECT_LT(e.far, 0.01 * voxel);
    EXPECT_LT(e.below, 1e-5);
    EXPECT_EQ(e.wrong_sign, 0);
  }
}

TEST(SdfBuild, OpenFlippedAndOverlappingBoxesKeepTheirSolidInside) {
  const double voxel = 0.05;
  const Vector3d lo(-0.4, -0.3, -0.3), hi(0.4, 0.3, 0.3);
  const TriangleMesh closed = test::make_box(lo.cast<float>(), hi.cast<float>());
  const RayIndex closed_index(closed);
  const SdfGrid reference = build_sdf(closed_index, {0, 0, 0}, {1.2, 1.0, 1.0}, voxel);

  // Flipped normals: the very same field.
  const TriangleMesh flipped = test::flip_winding(closed);
  const RayIndex flipped_index(flipped);
  const SdfGrid flipped_grid = build_sdf(flipped_index, {0, 0, 0}, {1.2, 1.0, 1.0}, voxel);
  ASSERT_EQ(flipped_grid.values.size(), reference.values.size());
  for (std::size_t v = 0; v < reference.values.size(); ++v) {
    // The closest-point arithmetic sees the vertices in another order: equal up to rounding.
    ASSERT_NEAR(flipped_grid.values[v], reference.values[v], 1e-6f) << v;
  }

  // One face missing: inside well away from the hole stays negative, outside stays positive.
  const TriangleMesh open = test::make_box(lo.cast<float>(), hi.cast<float>(), /*open_top=*/true);
  const RayIndex open_index(open);
  const SdfGrid open_grid = build_sdf(open_index, {0, 0, 0}, {1.2, 1.0, 1.0}, voxel);
  int inside_checked = 0;
  for (int i = 0; i < open_grid.dim_x; ++i) {
    for (int j = 0; j < open_grid.dim_y; ++j) {
      for (int k = 0; k < open_grid.dim_z; ++k) {
        const double expected = box_sdf(open_grid.node(i, j, k), lo, hi);
        if (expected < -voxel) {
          EXPECT_LT(open_grid.at(i, j, k), 0.f) << i << " " << j << " " << k;
          ++inside_checked;
        }
        if (expected > voxel) {
          EXPECT_GT(open_grid.at(i, j, k), 0.f) << i << " " << j << " " << k;
        }
      }
    }
  }
  EXPECT_GT(inside_checked, 100);

  // Two overlapping solids (one flipped) in one mesh: the union is solid, the overlap included.
  const Vector3d lo2(0.1, -0.1, -0.05), hi2(0.5, 0.4, 0.45);
  TriangleMesh both = closed;
  const TriangleMesh second = test::flip_winding(test::make_box(lo2.cast<float>(), hi2.cast<float>()));
  for (auto f : second.faces) both.faces.push_back({f[0] + 8, f[1] + 8, f[2] + 8});
  both.positions.insert(both.positions.end(), second.positions.begin(), second.positions.end());
  const RayIndex both_index(both);
  const SdfGrid both_grid = build_sdf(both_index, {0, 0, 0}, {1.2, 1.0, 1.0}, voxel);
  const Errors e = compare(
      both_grid, [&](const Vector3d& p) { return std::min(box_sdf(p, lo, hi), box_sdf(p, lo2, hi2)); }, voxel);
  EXPECT_EQ(e.wrong_sign, 0);
  EXPECT_LT(both_grid.at(17, 12, 13), 0.f);  // node (0.25, 0.1, 0.15): inside both boxes

  // The SDF's sign is InsideTest's decision at the (slightly jittered) node.
  const InsideTest inside(both_index);
  for (int i = 0; i < both_grid.dim_x; i += 3) {
    for (int j = 0; j < both_grid.dim_y; j += 3) {
      for (int k = 0; k < both_grid.dim_z; k += 3) {
        if (std::abs(both_grid.at(i, j, k)) < 0.01f) continue;
        EXPECT_EQ(both_grid.at(i, j, k) < 0, inside.inside(both_grid.node(i, j, k).cast<float>()));
      }
    }
  }
}

TEST(SdfBuild, SurfacesOutsideTheBoxAndUnsignedMode) {
  // A floor 1.2 m below the centre of a 1 m box: beyond the band of every node, so only the far-field seeds see
  // it; every value must be the exact height above it.
  const TriangleMesh floor = test::make_quad(5.f, -1.2f);
  const RayIndex index(floor);
  const SdfGrid grid = build_sdf(index, {0, 0, 0}, {1, 1, 1}, 0.05);
  double worst = 0;
  for (int i = 0; i < grid.dim_x; ++i) {
    for (int j = 0; j < grid.dim_y; ++j) {
      for (int k = 0; k < grid.dim_z; ++k) worst = std::max(worst, std::abs(grid.at(i, j, k) - (grid.node(i, j, k).z() + 1.2)));
    }
  }
  EXPECT_LT(worst, 1e-5);

  const TriangleMesh box = test::make_box({-0.2f, -0.2f, -0.2f}, {0.2f, 0.2f, 0.2f});
  const RayIndex box_index(box);
  const SdfGrid unsigned_grid = build_sdf(box_index, {0, 0, 0}, {1, 1, 1}, 0.1, SignMethod::none);
  EXPECT_NEAR(unsigned_grid.at(5, 5, 5), 0.2f, 1e-6f);
  EXPECT_EQ(parse_sign_method("none"), SignMethod::none);
  EXPECT_EQ(parse_sign_method("rays"), SignMethod::rays);
  EXPECT_EQ(parse_sign_method("parity"), SignMethod::parity);
  EXPECT_THROW(parse_sign_method("winding"), Error);

  EXPECT_THROW(build_sdf(box_index, {0, 0, 0}, {1, 1, 1}, 0.0), Error);
  EXPECT_THROW(build_sdf(box_index, {0, 0, 0}, {1, -1, 1}, 0.1), Error);
  EXPECT_THROW(build_sdf(box_index, {0, 0, 0}, {100, 100, 100}, 0.001), Error);
  const TriangleMesh empty;
  const RayIndex empty_index(empty);
  EXPECT_THROW(build_sdf(empty_index, {0, 0, 0}, {1, 1, 1}, 0.1), Error);
}

TEST(SdfBuild, OpenStairsAreNegativeBelowTheirTreadsUnlessSignedByParityAlone) {
  // Treads and risers only (three 0.3 m deep, 0.2 m high steps): the solid under them is signed by the winding.
  const TriangleMesh stairs = test::make_open_stairs(3, 1.f, 0.3f, 0.2f);
  const RayIndex index(stairs);
  const SdfGrid grid = build_sdf(index, {0.5, 0.45, 0.3}, {1.2, 1.4, 1.0}, 0.05);
  const SdfGrid parity = build_sdf(index, {0.5, 0.45, 0.3}, {1.2, 1.4, 1.0}, 0.05, SignMethod::parity);
  const InsideTest inside(index);
  int solid = 0, air = 0;
  for (int i = 0; i < grid.dim_x; ++i) {
    for (int j = 0; j < grid.dim_y; ++j) {
      for (int k = 0; k < grid.dim_z; ++k) {
        const Vector3d p = grid.node(i, j, k);
        const int step = static_cast<int>(std::floor(p.y() / 0.3));
        const bool under_a_tread = p.x() > 0.05 && p.x() < 0.95 && step >= 0 && step < 3 &&
                                   std::abs(p.y() - 0.3 * (step + 0.5)) < 0.1 && p.z() > 0.02 &&
                                   p.z() < 0.2 * (step + 1) - 0.05;
        const bool above_a_tread = step >= 0 && step < 3 && p.z() > 0.2 * (step + 1) + 0.05;
        if (under_a_tread) {
          EXPECT_LT(grid.at(i, j, k), 0.f) << p.transpose();
          EXPECT_GT(parity.at(i, j, k), 0.f) << p.transpose();
          EXPECT_TRUE(inside.inside(p.cast<float>())) << p.transpose();
          ++solid;
        }
        if (above_a_tread) {
          EXPECT_GT(grid.at(i, j, k), 0.f) << p.transpose();
          EXPECT_FALSE(inside.inside(p.cast<float>())) << p.transpose();
          ++air;
        }
      }
    }
  }
  EXPECT_GT(solid, 50);
  EXPECT_GT(air, 200);
}

SdfGrid random_grid(int nx, int ny, int nz, unsigned seed) {
  SdfGrid grid;
  grid.min = {-0.7, 0.2, -1.1};
  grid.max = {0.9, 1.4, 0.3};
  grid.dim_x = nx;
  grid.dim_y = ny;
  grid.dim_z = nz;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(-1.f, 1.f);
  grid.values.resize(grid.num_voxels());
  for (float& v : grid.values) v = value(rng);
  return grid;
}

TEST(SdfSample, NodesLinearityClampingAndGradient) {
  SdfGrid grid = random_grid(5, 4, 6, 1);
  validate(grid, "test");
  // At the nodes the sampler returns the stored values.
  for (int i = 0; i < grid.dim_x; ++i) {
    for (int j = 0; j < grid.dim_y; ++j) {
      for (int k = 0; k < grid.dim_z; ++k) {
        EXPECT_NEAR(sample(grid, grid.node(i, j, k).cast<float>()), grid.at(i, j, k), 1e-5f);
      }
    }
  }
  // A linear field is reproduced exactly, with its gradient, anywhere inside the box.
  const Vector3d slope(0.5, -2.0, 1.25);
  SdfGrid linear = grid;
  for (int i = 0; i < grid.dim_x; ++i) {
    for (int j = 0; j < grid.dim_y; ++j) {
      for (int k = 0; k < grid.dim_z; ++k) linear.values[grid.index(i, j, k)] = static_cast<float>(slope.dot(grid.node(i, j, k)) + 0.3);
    }
  }
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  for (int n = 0; n < 100; ++n) {
    const Vector3d p = grid.min + Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(grid.max - grid.min);
    const SdfSample s = sample_with_gradient(linear, p.cast<float>());
    EXPECT_NEAR(s.value, slope.dot(p) + 0.3, 1e-5);
    EXPECT_LT((s.gradient.cast<double>() - slope).norm(), 1e-4);
  }
  // Outside the box the coordinate is clamped: the border value, and no gradient along that axis.
  const Vector3f beyond_x(2.0f, 0.8f, -0.4f);
  const SdfSample clamped = sample_with_gradient(linear, beyond_x);
  EXPECT_NEAR(clamped.value, slope.dot(Vector3d(0.9, 0.8, -0.4)) + 0.3, 1e-5);
  EXPECT_EQ(clamped.gradient.x(), 0.f);
  EXPECT_NEAR(clamped.gradient.y(), slope.y(), 1e-4);
  EXPECT_NEAR(clamped.gradient.z(), slope.z(), 1e-4);
  const SdfSample corner = sample_with_gradient(linear, Vector3f(-5.f, -5.f, 5.f));
  EXPECT_NEAR(corner.value, linear.at(0, 0, grid.dim_z - 1), 1e-6f);
  EXPECT_EQ(corner.gradient, Vector3f::Zero());

  // On a random field the gradient is the finite difference of the sampler (inside a cell).
  for (int n = 0; n < 50; ++n) {
    const Vector3d p = grid.min + Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(grid.max - grid.min);
    const SdfSample s = sample_with_gradient(grid, p.cast<float>());
    for (int a = 0; a < 3; ++a) {
      const float h = 1e-3f;
      Vector3f plus = p.cast<float>(), minus = p.cast<float>();
      plus[a] += h;
      minus[a] -= h;
      const float fd = (sample(grid, plus) - sample(grid, minus)) / (2 * h);
      // A finite difference across a cell face averages two slopes; skip those rare straddles.
      const float spacing = static_cast<float>(grid.spacing()[a]);
      const float u = (p[a] - static_cast<float>(grid.min[a])) / spacing;
      if (std::abs(u - std::round(u)) * spacing < 2 * h) continue;
      EXPECT_NEAR(s.gradient[a], fd, 2e-2f * std::max(1.f, std::abs(fd))) << a;
    }
  }

  grid.values.pop_back();
  EXPECT_THROW(validate(grid, "test"), Error);
  SdfGrid flat = random_grid(3, 1, 3, 3);
  EXPECT_THROW(validate(flat, "test"), Error);
}

}  // namespace
}  // namespace genzi::scene
