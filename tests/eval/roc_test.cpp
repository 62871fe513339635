#include "genzi/eval/roc.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::eval {
namespace {

TEST(RocAuc, PerfectSeparationIsOne) {
  const std::vector<double> pos{0.9, 0.8, 0.7};
  const std::vector<double> neg{0.1, 0.2, 0.3, 0.4};
  EXPECT_DOUBLE_EQ(roc_auc(pos, neg), 1.0);
}

TEST(RocAuc, InvertedSeparationIsZero) {
  const std::vector<double> pos{0.1, 0.2};
  const std::vector<double> neg{0.5, 0.6, 0.7};
  EXPECT_DOUBLE_EQ(roc_auc(pos, neg), 0.0);
}

TEST(RocAuc, AllTiedIsOneHalf) {
  const std::vector<double> pos{0.5, 0.5, 0.5};
  const std::vector<double> neg{0.5, 0.5};
  EXPECT_DOUBLE_EQ(roc_auc(pos, neg), 0.5);
}

TEST(RocAuc, WorkedExampleWithTies) {
  // Pairs (p, n): 3 vs {1, 2, 3, 4} -> 2 wins + 1 tie = 2.5; 2 vs {1, 2, 3, 4} -> 1 win + 1 tie = 1.5;
  // 5 vs all -> 4. Total 8 of 12 pairs.
  const std::vector<double> pos{3.0, 2.0, 5.0};
  const std::vector<double> neg{1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(roc_auc(pos, neg), 8.0 / 12.0);
}

TEST(RocAuc, EmptyClassOrNonFiniteScoreThrows) {
  const std::vector<double> some{1.0};
  const std::vector<double> none;
  const std::vector<double> nan{std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(roc_auc(none, some), genzi::Error);
  EXPECT_THROW(roc_auc(some, none), genzi::Error);
  EXPECT_THROW(roc_auc(nan, some), genzi::Error);
}

}  // namespace
}  // namespace genzi::eval
