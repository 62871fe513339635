#include "genzi/lift/box_pairs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace genzi::lift {
namespace {

using Pairs = std::vector<std::pair<int64_t, int64_t>>;

Box box(float x, float y, float z, float size) { return {{x, y, z}, {x + size, y + size, z + size}}; }

Pairs all_overlapping(const std::vector<Box>& boxes) {
  Pairs pairs;
  for (std::size_t a = 0; a < boxes.size(); ++a)
    for (std::size_t b = a + 1; b < boxes.size(); ++b)
      if (overlap(boxes[a], boxes[b])) pairs.emplace_back(int64_t(a), int64_t(b));
  return pairs;
}

// Many small boxes, a few large ones, and clusters far from the rest: the grid's cell edge follows the mean box,
// so large boxes span many cells and clusters share a cell; each pair must still come out exactly once.
std::vector<Box> mixed_boxes(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> position(-1.0f, 1.0f), small(0.0f, 0.05f), large(0.3f, 1.5f);
  std::vector<Box> boxes;
  for (int i = 0; i < 1500; ++i) boxes.push_back(box(position(rng), position(rng), position(rng), small(rng)));
  for (int i = 0; i < 6; ++i) boxes.push_back(box(position(rng), position(rng), position(rng), large(rng)));
  for (int i = 0; i < 200; ++i) boxes.push_back(box(5.0f + 0.001f * float(i % 7), 0.0f, 0.0f, 0.002f));
  return boxes;
}

TEST(BoxPairs, FindsExactlyTheOverlappingPairsOnce) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<Box> boxes = mixed_boxes(seed);
    const BoxPairs found = overlapping_box_pairs(boxes);
    const Pairs expected = all_overlapping(boxes);
    EXPECT_EQ(found.pairs, expected) << "seed " << seed;
    EXPECT_EQ(found.overlapping, int64_t(expected.size()));
  }
}

TEST(BoxPairs, TouchingBoxesOverlapAndTheFilterDecidesWhatIsKept) {
  // Closed boxes: sharing a face or a corner is an overlap.
  const std::vector<Box> boxes = {box(0, 0, 0, 1), box(1, 0, 0, 1), box(1, 1, 1, 1), box(3, 3, 3, 1)};
  const BoxPairs found = overlapping_box_pairs(boxes, [](int64_t a, int64_t b) { return a < b && b != 2; });
  EXPECT_EQ(found.pairs, (Pairs{{0, 1}}));
  EXPECT_EQ(found.overlapping, 3);
}

TEST(BoxPairs, IdenticalPointsAndNonFiniteBoxes) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Box> boxes(5, box(0.5f, 0.5f, 0.5f, 0.0f));  // every box the same point: cell edge 0
  boxes.push_back({{nan, 0, 0}, {1, 1, 1}});
  boxes.push_back({{-inf, -inf, -inf}, {inf, inf, inf}});
  const BoxPairs found = overlapping_box_pairs(boxes);
  EXPECT_EQ(found.pairs.size(), 10u);  // the 5 points pairwise; the non-finite boxes overlap nothing
  for (const auto& [a, b] : found.pairs) EXPECT_LT(b, 5);
  EXPECT_TRUE(overlapping_box_pairs(std::vector<Box>{}).pairs.empty());
  EXPECT_TRUE(overlapping_box_pairs(std::vector<Box>{box(0, 0, 0, 1)}).pairs.empty());
}

}  // namespace
}  // namespace genzi::lift
