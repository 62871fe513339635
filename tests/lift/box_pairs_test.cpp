#include "genzi/lift/box_pairs.h"

#include "genzi/core/error.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace genzi::lift {
namespace {

using Pairs = std::vector<std::pair<int64_t, int64_t>>;

Box box(float x, float y, float z, float size) { return {{x, y, z}, {x + size, y + size, z + size}}; }

bool empty(const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(b.lower[k]) || !std::isfinite(b.upper[k]) || b.lower[k] > b.upper[k]) return true;
  return false;
}

Pairs brute_force(const std::vector<Box>& boxes) {
  Pairs pairs;
  for (std::size_t a = 0; a < boxes.size(); ++a)
    for (std::size_t b = a + 1; b < boxes.size(); ++b)
      if (!empty(boxes[a]) && !empty(boxes[b]) && overlap(boxes[a], boxes[b])) pairs.emplace_back(int64_t(a), int64_t(b));
  return pairs;
}

void expect_brute_force(const std::vector<Box>& boxes, const char* what) {
  const BoxPairs found = overlapping_box_pairs(boxes);
  const Pairs expected = brute_force(boxes);
  EXPECT_EQ(found.pairs, expected) << what;
  EXPECT_EQ(found.overlapping, int64_t(expected.size())) << what;
}

std::vector<Box> small_boxes(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> position(-1.0f, 1.0f), size(0.0f, 0.05f);
  std::vector<Box> boxes;
  for (int i = 0; i < count; ++i) boxes.push_back(box(position(rng), position(rng), position(rng), size(rng)));
  return boxes;
}

TEST(BoxPairs, FindsExactlyTheOverlappingPairsOnce) {
  for (unsigned seed : {1u, 2u, 3u}) {
    std::vector<Box> boxes = small_boxes(seed, 1500);
    // Large boxes span many cells; a tight cluster shares cells.
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> position(-1.0f, 1.0f), large(0.3f, 1.5f);
    for (int i = 0; i < 6; ++i) boxes.push_back(box(position(rng), position(rng), position(rng), large(rng)));
    for (int i = 0; i < 200; ++i) boxes.push_back(box(5.0f + 0.001f * float(i % 7), 0.0f, 0.0f, 0.002f));
    expect_brute_force(boxes, "mixed sizes");
  }
}

TEST(BoxPairs, BoxesTouchingOnCellBoundariesOverlap) {
  // Unit boxes on an integer lattice: neighbours share faces, edges and corners exactly, on cell boundaries
  // whatever the edge (a power of two times the median size).
  std::vector<Box> boxes;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 3; ++z) boxes.push_back(box(float(x), float(y), float(z), 1.0f));
  const BoxPairs found = overlapping_box_pairs(boxes);
  EXPECT_EQ(found.pairs, brute_force(boxes));
  // Each box meets its up to 26 lattice neighbours: per axis of n places, n + 2 (n - 1) ordered (i, j) with
  // |i - j| <= 1; the product less the 108 boxes themselves, halved.
  EXPECT_EQ(found.pairs.size(), std::size_t((16 * 16 * 7 - 108) / 2));
}

TEST(BoxPairs, OneHugeOrFarBoxAmongSmallOnes) {
  const float big = std::numeric_limits<float>::max();
  std::vector<Box> boxes = small_boxes(4, 2000);
  boxes.push_back({{-2, -2, -2}, {2, 2, 2}});                // contains everything
  boxes.push_back({{-big, -big, -big}, {big, big, big}});    // as large as a float box gets
  boxes.push_back(box(1e30f, 1e30f, 1e30f, 1e25f));           // far away
  boxes.push_back(box(-1e30f, 0, 0, 1.0f));                   // far the other way
  boxes.push_back({{0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f}});  // a point
  boxes.push_back(box(1e-40f, 1e-40f, 1e-40f, 1e-42f));       // denormal-sized
  expect_brute_force(boxes, "huge and far boxes");
}

TEST(BoxPairs, EmptyBoxesOverlapNothing) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Box> boxes = small_boxes(5, 300);
  boxes.push_back({{nan, 0, 0}, {1, 1, 1}});
  boxes.push_back({{-inf, -inf, -inf}, {inf, inf, inf}});
  boxes.push_back({{1, -1, -1}, {-1, 1, 1}});  // lower > upper in x, as if spanning x in [-1, 1]
  boxes.push_back({{-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, -0.6f}});
  expect_brute_force(boxes, "empty boxes");
  const BoxPairs found = overlapping_box_pairs(boxes);
  for (const auto& [a, b] : found.pairs) EXPECT_LT(b, 300);
}

TEST(BoxPairs, IdenticalPointsAndTinyInputs) {
  const std::vector<Box> points(5, box(0.5f, 0.5f, 0.5f, 0.0f));  // every box the same point: edge 0
  EXPECT_EQ(overlapping_box_pairs(points).pairs.size(), 10u);
  EXPECT_TRUE(overlapping_box_pairs(std::vector<Box>{}).pairs.empty());
  EXPECT_TRUE(overlapping_box_pairs(std::vector<Box>{box(0, 0, 0, 1)}).pairs.empty());
}

TEST(BoxPairs, TheFilterSeesEachOverlappingPairOnceAndDecides) {
  const std::vector<Box> boxes = small_boxes(6, 3000);
  std::atomic<int64_t> calls{0};
  const BoxPairs found = overlapping_box_pairs(boxes, [&](int64_t a, int64_t b) {
    ++calls;
    return a < b && (a + b) % 2 == 0;
  });
  Pairs expected;
  for (const auto& p : brute_force(boxes))
    if ((p.first + p.second) % 2 == 0) expected.push_back(p);
  EXPECT_EQ(found.pairs, expected);
  EXPECT_EQ(calls.load(), found.overlapping);
  EXPECT_THROW(overlapping_box_pairs(boxes, [](int64_t, int64_t) -> bool { throw std::runtime_error("keep"); }),
               std::runtime_error);
}

TEST(BoxPairs, PairsSharingAnIdAreCountedAndGoNoFurther) {
  // Small boxes plus one that spans them all (tested against every box, outside the grid).
  std::vector<Box> boxes = small_boxes(8, 3000);
  boxes.push_back({{-1, -1, -1}, {2, 2, 2}});
  std::vector<BoxIds> ids(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const auto v = static_cast<int32_t>(i);
    ids[i] = {v % 50, 100 + v % 7, 1000 + v};  // shared with the boxes 50 apart and those 7 apart
  }
  const auto share = [&](int64_t a, int64_t b) {
    for (int32_t i : ids[std::size_t(a)])
      for (int32_t j : ids[std::size_t(b)])
        if (i == j) return true;
    return false;
  };
  std::atomic<int64_t> calls{0}, shared_calls{0};
  const BoxPairs found = overlapping_box_pairs(
      boxes,
      [&](int64_t a, int64_t b) {
        ++calls;
        if (share(a, b)) ++shared_calls;
        return true;
      },
      ids);
  const Pairs all = brute_force(boxes);
  Pairs expected;
  for (const auto& p : all)
    if (!share(p.first, p.second)) expected.push_back(p);
  ASSERT_GT(all.size(), expected.size());
  EXPECT_EQ(found.pairs, expected);
  EXPECT_EQ(found.overlapping, int64_t(all.size()));
  EXPECT_EQ(found.sharing_ids, int64_t(all.size() - expected.size()));
  EXPECT_EQ(calls.load(), int64_t(expected.size()));
  EXPECT_EQ(shared_calls.load(), 0);
  EXPECT_EQ(overlapping_box_pairs(boxes).sharing_ids, 0);
  ids.pop_back();
  EXPECT_THROW(overlapping_box_pairs(boxes, {}, ids), Error);
}

TEST(BoxPairs, AGridPlacedFromASampleFindsEveryPair) {
  // Over 8192 boxes the grid's medians come from every second box or sparser: make those points in a far corner
  // and the others ordinary boxes, so that the sample misjudges both the boxes' size and their centre.
  std::vector<Box> boxes = small_boxes(10, 12000);
  for (std::size_t i = 0; i < boxes.size(); i += 2) boxes[i] = box(5.0f + 1e-4f * float(i % 7), 5.0f, 5.0f, 0.0f);
  expect_brute_force(boxes, "sampled layout");
}

TEST(BoxPairs, SameResultOnOneThreadAndOnMany) {
  const std::vector<Box> boxes = small_boxes(7, 5000);
  const BoxPairs many = overlapping_box_pairs(boxes);
  BoxPairs one;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = overlapping_box_pairs(boxes);
  }
  EXPECT_EQ(one.pairs, many.pairs);
  EXPECT_EQ(one.overlapping, many.overlapping);
}

}  // namespace
}  // namespace genzi::lift
