#include "genzi/imagine/dynamic_mask.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "genzi/core/error.h"

namespace genzi::imagine {

std::vector<double> cosine_weights(double start, double end, int count) {
  const double lo = std::min(start, end), hi = std::max(start, end);
  std::vector<double> weights;
  for (int j = 0; j < count; ++j) {
    weights.push_back(lo + 0.5 * (hi - lo) * (1 + std::cos(std::numbers::pi * j / count)));
  }
  if (start < end) std::reverse(weights.begin(), weights.end());
  return weights;
}

at::Tensor step_attention_map(const std::vector<at::Tensor>& layer_maps, const std::vector<std::int64_t>& token_indices) {
  require(!layer_maps.empty(), "no cross-attention maps were captured at the mask resolution",
          {.field = "attention capture", .expected = "at least one layer at 16×16 tokens"});
  std::vector<at::Tensor> conditional;
  for (const at::Tensor& map : layer_maps) conditional.push_back(map[map.size(0) - 1].to(at::kFloat));
  const at::Tensor mean = at::stack(conditional).mean(0);  // [side², tokens]
  const auto side = static_cast<std::int64_t>(std::lround(std::sqrt(static_cast<double>(mean.size(0)))));
  require(side * side == mean.size(0), "captured attention is not a square map",
          {.field = "attention capture", .value = std::to_string(mean.size(0)), .expected = "side² queries"});
  const at::Tensor index = at::tensor(token_indices, at::kLong);
  return mean.index_select(1, index).view({side, side, static_cast<std::int64_t>(token_indices.size())});
}

at::Tensor attention_mask(const std::vector<at::Tensor>& step_maps, int step, int average_steps, double quantile,
                          std::int64_t height, std::int64_t width) {
  require(step >= 0 && step < static_cast<int>(step_maps.size()), "no attention map for the mask step",
          {.field = "step", .value = std::to_string(step)});
  const int first = std::max(0, step - average_steps + 1);
  std::vector<at::Tensor> window(step_maps.begin() + first, step_maps.begin() + step + 1);
  const at::Tensor summed = at::stack(window).mean(0).sum(-1);  // [side, side]
  const at::Tensor pooled = at::avg_pool2d(summed.unsqueeze(0).unsqueeze(0), {3, 3}, {1, 1}, {1, 1},
                                           /*ceil_mode=*/false, /*count_include_pad=*/true);
  // The reference upsamples in fp16 on the GPU; CPU torch 1.13 has no half bicubic, and float32 only
  // moves the quantile by rounding.
  const at::Tensor upsampled = at::upsample_bicubic2d(pooled, {height, width}, /*align_corners=*/false);
  const at::Tensor values = upsampled.flatten();
  const at::Tensor threshold = at::quantile(values, quantile);
  return (upsampled[0][0] >= threshold).to(at::kFloat);
}

std::vector<std::int64_t> resolve_token_indices(const std::vector<std::int64_t>& indices, std::int64_t n_tokens) {
  std::vector<std::int64_t> positions;
  for (const std::int64_t index : indices) {
    const std::int64_t position = index < 0 ? n_tokens + index : index;
    require(position >= 0 && position < n_tokens, "token index outside the prompt's tokens",
            {.field = "token_indices", .value = std::to_string(index),
             .expected = fmt::format("-{}..{}", n_tokens, n_tokens - 1)});  // (GCC 12 warns falsely on "-" + string)
    positions.push_back(position);
  }
  require(!positions.empty(), "no human token selected", {.field = "token_indices", .expected = "at least one index"});
  return positions;
}

at::Tensor binarize_mask(const at::Tensor& mask) { return (mask >= 0.5).to(at::kFloat); }

at::Tensor latent_mask(const at::Tensor& mask, std::int64_t latent_height, std::int64_t latent_width) {
  return at::upsample_nearest2d(binarize_mask(mask).view({1, 1, mask.size(-2), mask.size(-1)}), {latent_height, latent_width});
}

}  // namespace genzi::imagine
