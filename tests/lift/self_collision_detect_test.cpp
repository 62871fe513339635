// The reusing tracker: the same pairs as a fresh search at every call, whichever way it answers, and its switch
// to exact searches when candidates found with inflated boxes go unused.
#include "genzi/lift/self_collision_detect.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace genzi::lift {
namespace {

using Eigen::Vector3d;

// A fixed triangle in the z = 0 plane, a far fixed one (so that no rigid motion explains the third's), and a
// vertical triangle that crosses the first at even offsets and misses it at odd ones.
std::vector<Vector3d> mesh_at(int offset) {
  const double x = 0.2 + 1.0 * (offset % 2) + 0.02 * offset;
  return {{0, 0, 0},  {1, 0, 0},   {0, 1, 0},           // 0: fixed
          {5, 5, 5},  {6, 5, 5},   {5, 6, 5},           // 1: fixed, far
          {x, 0.2, -0.5}, {x, 0.2, 0.5}, {x, 0.6, 0.0}};  // 2: moving
}

const std::vector<std::array<int64_t, 3>> kFaces = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};

TEST(IntersectingTriangleTracker, ExactSearchesReplaceUnusedCandidatesAndFindTheSamePairs) {
  IntersectingTriangleTracker tracker(kFaces, /*margin=*/0.01);
  auto check = [&](int offset, const char* what) {
    const std::vector<Vector3d> vertices = mesh_at(offset);
    const TriangleCollisions fresh = find_intersecting_triangles(vertices, kFaces, 16);
    const TriangleCollisions tracked = tracker.find(vertices, 16);
    EXPECT_EQ(tracked.pairs, fresh.pairs) << what << ", offset " << offset;
    EXPECT_EQ(tracked.candidates, offset % 2 == 0 ? 1 : 0) << what << ", offset " << offset;
    EXPECT_EQ(tracked.pairs.size(), offset % 2 == 0 ? 1u : 0u) << what << ", offset " << offset;
  };
  check(0, "first call");
  EXPECT_EQ(tracker.rebuilds(), 1);
  // Each call moves the third triangle by about 1 m, beyond the margin, so the candidates just found go unused.
  const int exact = static_cast<int>(IntersectingTriangleTracker::kExactSearchesBeforeRetry);
  for (int i = 1; i <= exact; ++i) check(i, "moved");
  EXPECT_EQ(tracker.rebuilds(), 1);
  EXPECT_EQ(tracker.exact_searches(), exact);
  check(exact + 1, "retry");
  EXPECT_EQ(tracker.rebuilds(), 2);
  check(exact + 1, "unmoved");  // reused
  EXPECT_EQ(tracker.rebuilds(), 2);
  // Candidates that were reused earn a candidate search at the next move.
  check(exact + 2, "moved after a reuse");
  EXPECT_EQ(tracker.rebuilds(), 3);
  EXPECT_EQ(tracker.exact_searches(), exact);
}

}  // namespace
}  // namespace genzi::lift
