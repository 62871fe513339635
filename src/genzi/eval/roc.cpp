#include "genzi/eval/roc.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::eval {
namespace {

void require_finite(std::span<const double> scores, const char* field) {
  for (std::size_t i = 0; i < scores.size(); ++i) {
    require(std::isfinite(scores[i]), "ROC score is not finite",
            {.field = std::string(field) + "[" + std::to_string(i) + "]", .value = std::to_string(scores[i]),
             .expected = "a finite number"});
  }
}

}  // namespace

double roc_auc(std::span<const double> positive_scores, std::span<const double> negative_scores) {
  require(!positive_scores.empty(), "ROC AUC needs at least one positive score",
          {.field = "positive_scores", .value = "0 scores", .expected = ">= 1 score"});
  require(!negative_scores.empty(), "ROC AUC needs at least one negative score",
          {.field = "negative_scores", .value = "0 scores", .expected = ">= 1 score"});
  require_finite(positive_scores, "positive_scores");
  require_finite(negative_scores, "negative_scores");

  // Rank-sum form of Mann-Whitney: sort the negatives once, then each positive counts the negatives strictly
  // below it plus half of those equal to it. O((P + N) log N) rather than O(P * N).
  std::vector<double> negatives(negative_scores.begin(), negative_scores.end());
  std::sort(negatives.begin(), negatives.end());
  double wins = 0.0;
  for (const double score : positive_scores) {
    const auto below = std::lower_bound(negatives.begin(), negatives.end(), score);
    const auto not_above = std::upper_bound(below, negatives.end(), score);
    wins += static_cast<double>(below - negatives.begin()) + 0.5 * static_cast<double>(not_above - below);
  }
  return wins / (static_cast<double>(positive_scores.size()) * static_cast<double>(negatives.size()));
}

}  // namespace genzi::eval
