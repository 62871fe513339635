#include "genzi/views/candidates.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace genzi::views {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

TEST(Candidates, FibonacciSphereFollowsTheReferenceFormula) {
  const auto sphere = fibonacci_sphere(256);
  ASSERT_EQ(sphere.size(), 256u);
  EXPECT_TRUE(sphere[0].isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(sphere[255].isApprox(Eigen::Vector3d(0, -1, 0)));
  // i = 1: y = 1 - 2/255, theta = pi (sqrt 5 - 1).
  const double y = 1.0 - 2.0 / 255.0, r = std::sqrt(1 - y * y), theta = std::numbers::pi * (std::sqrt(5.0) - 1.0);
  EXPECT_TRUE(sphere[1].isApprox(Eigen::Vector3d(r * std::cos(theta), y, r * std::sin(theta)), 1e-12));
  for (const auto& d : sphere) EXPECT_NEAR(d.norm(), 1.0, 1e-12);
}

TEST(Candidates, KeepTheLowElevationBandAndTheNormalCone) {
  ViewOptions options;
  const Eigen::Vector3d p(1, 2, 0.5);
  const auto sphere = fibonacci_sphere(options.num_candidates);
  const auto all = candidate_eyes(p, std::nullopt, options);
  // About a quarter of the sphere lies strictly between 0 and 30 degrees of elevation.
  EXPECT_GT(all.size(), 56u);
  EXPECT_LT(all.size(), 72u);
  std::size_t next = 0;
  for (int i = 0; i < int(sphere.size()); ++i) {
    const double to_up = angle_deg(sphere[i], options.up);
    const bool in_band = to_up > 60.0 && to_up < 90.0;
    const bool listed = next < all.size() && all[next].index == i;
    EXPECT_EQ(in_band, listed) << "direction " << i;
    if (listed) {
      EXPECT_NEAR((all[next].eye - p).norm(), options.distance, 1e-12);
      EXPECT_TRUE(all[next].direction.isApprox(sphere[i]));
      ++next;
    }
  }
  EXPECT_EQ(next, all.size());

  // A normal pointing along +x drops the directions more than 135 degrees from it (those looking from -x).
  const Eigen::Vector3d normal(1, 0, 0);
  const auto coned = candidate_eyes(p, normal, options);
  EXPECT_LT(coned.size(), all.size());
  EXPECT_GT(coned.size(), all.size() / 2);
  for (const Candidate& c : coned) EXPECT_LT(angle_deg(c.direction, normal), 135.0);
  options.use_at_normal = false;
  EXPECT_EQ(candidate_eyes(p, normal, options).size(), all.size());
}

}  // namespace
}  // namespace genzi::views
