#pragma once
// ROC AUC of a score that should rank one class above another (reference-spec §8.3, e.g. the view weights of
// clean views against those of outlier views).
#include <span>

namespace genzi::eval {

// The probability that a random positive scores above a random negative, ties counting one half
// (the Mann-Whitney U statistic divided by n_pos * n_neg). 1 separates perfectly, 0.5 is chance, 0 is
// perfectly inverted. Throws genzi::Error when either class is empty or a score is not finite.
double roc_auc(std::span<const double> positive_scores, std::span<const double> negative_scores);

}  // namespace genzi::eval
