#include "genzi/imagine/dynamic_mask_observer.h"

#include <array>
#include <string_view>

#include "genzi/core/error.h"

namespace genzi::imagine {
namespace {
// Tried in this order, the reference's own prefix ("a woman") first; the first word the prompt contains wins.
constexpr std::array<std::string_view, 12> kHumanWords = {"woman", "man",   "person", "girl",  "boy",   "lady",
                                                          "guy",   "child", "kid",    "human", "people", "someone"};
}  // namespace

DynamicMaskObserver::DynamicMaskObserver(DynamicMaskSettings settings, std::vector<std::int64_t> token_positions,
                                         std::int64_t height, std::int64_t width)
    : settings_(settings), token_positions_(std::move(token_positions)), height_(height), width_(width) {
  require(settings_.start >= 0 && settings_.stop >= settings_.start, "dynamic mask steps out of order",
          {.field = "dynamic_mask_stop", .value = std::to_string(settings_.stop),
           .expected = ">= dynamic_mask_start " + std::to_string(settings_.start)});
  require(!token_positions_.empty(), "no human token selected", {.field = "token_indices", .expected = "at least one"});
  thresholds_ = cosine_weights(settings_.threshold_start, settings_.threshold_end, settings_.stop - settings_.start);
}

std::optional<at::Tensor> DynamicMaskObserver::after_step(const nn::InpaintStep& step) {
  if (step.index >= settings_.stop) return std::nullopt;
  require(static_cast<std::size_t>(step.index) == step_maps_.size(), "dynamic mask steps were skipped",
          {.field = "step", .value = std::to_string(step.index), .expected = std::to_string(step_maps_.size())});
  step_maps_.push_back(step_attention_map(step.attention, token_positions_));
  if (step.index < settings_.start) return std::nullopt;
  const double quantile = thresholds_[static_cast<std::size_t>(step.index - settings_.start)];
  return attention_mask(step_maps_, step.index, settings_.average_steps, quantile, height_, width_);
}

std::vector<std::int64_t> human_token_positions(const nn::ClipTokenizer& tokenizer, const std::string& prompt,
                                                const std::string& field) {
  for (const std::string_view word : kHumanWords) {
    const std::vector<std::size_t> positions = tokenizer.word_positions(prompt, word);
    if (!positions.empty()) return {positions.begin(), positions.end()};
  }
  throw Error("the prompt names no person, so the human tokens for the dynamic mask are unknown",
              {.field = field, .value = prompt, .expected = "a prompt with e.g. \"a woman\" or \"a man\", or explicit token indices"});
}

}  // namespace genzi::imagine
