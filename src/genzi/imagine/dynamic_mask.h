#pragma once
// The reference's dynamic inpainting masks (spec §4.4–4.5): during the first denoising steps the region to
// paint is re-derived from where the human tokens' cross-attention falls.
#include <ATen/ATen.h>

#include <cstdint>
#include <vector>

namespace genzi::imagine {

struct DynamicMaskSettings {
  int start = 0;                  // first step whose result updates the mask (vlm.dynamic_mask_starts)
  int stop = 25;                  // the mask is updated after steps start..stop-1, then frozen
  int average_steps = 3;          // attention maps of this many steps, the current one included
  double threshold_start = 0.7;   // quantile levels, on the cosine schedule between the two
  double threshold_end = 0.7;
};

// The reference's cosine_weights(start, end, count): w_j = lo + (hi − lo)(1 + cos(πj/count))/2 for
// j = 0..count−1, from hi down towards lo, reversed when start < end.
std::vector<double> cosine_weights(double start, double end, int count);

// One step's aggregated map from the captured cross-attention layers (each [B, side², tokens], already
// averaged over heads): the conditional half under CFG (the last batch entry), averaged over layers, at the
// selected token positions: [side, side, |token_indices|].
at::Tensor step_attention_map(const std::vector<at::Tensor>& layer_maps, const std::vector<std::int64_t>& token_indices);

// The mask after step `step` (§4.5 a–d): the mean of the maps of steps max(0, step − average_steps + 1)..step,
// summed over tokens, 3×3 average pooling (zero padding, divisor 9), bicubic upsampling to height×width,
// and M ≥ the `quantile` quantile. Returns a float mask [height, width] of 0 and 1 (1 = paint).
at::Tensor attention_mask(const std::vector<at::Tensor>& step_maps, int step, int average_steps, double quantile,
                          std::int64_t height, std::int64_t width);

// The prompt's token positions (§4.3): negative indices count from the end of the unpadded encoding
// (n_tokens + index, BOS and EOS counted). Throws genzi::Error for positions outside it.
std::vector<std::int64_t> resolve_token_indices(const std::vector<std::int64_t>& indices, std::int64_t n_tokens);

// The pipeline's mask preprocessing (model-facts §1.7): binarised at 0.5, and nearest-downsampled to the
// latent size: [1, 1, h/8, w/8] from a [height, width] mask.
at::Tensor binarize_mask(const at::Tensor& mask);
at::Tensor latent_mask(const at::Tensor& mask, std::int64_t latent_height, std::int64_t latent_width);

}  // namespace genzi::imagine
