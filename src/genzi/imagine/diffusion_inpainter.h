#pragma once
// One view inpainted the reference's way (spec §4): stage 0 starts from an empty mask and lets the
// cross-attention of the human tokens decide where the person goes (dynamic masks, §4.4–4.5); stage 1 paints
// inside a fixed mask (the prior's dilated silhouette, §4.2). Images in and out are 8-bit RGB.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/imagine/dynamic_mask.h"
#include "genzi/nn/sd_inpaint_pipeline.h"

namespace genzi::imagine {

struct DiffusionInpaintSettings {
  int steps = 50;
  double guidance = 7.5;
  DynamicMaskSettings dynamic;
  // §4.3 token indices into the prompt's encoding (negative: from its end). Empty: the tokens of the first
  // person word the prompt contains ("woman", "man", ...; human_token_positions).
  std::vector<std::int64_t> token_indices;
  int record_mask_every = 5;  // the reference saves the masks of steps 0, 5, …, 45
  // Side of the cross-attention layers the dynamic mask reads; 0: the image side / 32 (16 at 512², the
  // reference's attn_res, i.e. the UNet's third level).
  int attention_side = 0;
};

struct InpaintedView {
  Image8 image;  // RGB, the input's size
  Image8 mask;   // the mask of the last step, 1 channel 0/255
  // (step, the latent-resolution mask the UNet saw, upscaled by nearest neighbour, 3 channels) for the recorded
  // steps, as the reference's view{v}/mask_{i}.png.
  std::vector<std::pair<int, Image8>> step_masks;
  std::vector<std::int64_t> token_positions;  // dynamic mode: the prompt positions whose attention made the mask
};

class DiffusionInpainter {
 public:
  using Progress = std::function<void(int done, int total)>;

  // `pipeline` must outlive the inpainter.
  DiffusionInpainter(nn::StableDiffusionInpaint& pipeline, DiffusionInpaintSettings settings);

  // Stage 0: dynamic masks (square images only: the attention maps are side × side).
  InpaintedView dynamic(const Image8& view, const std::string& prompt, const std::string& negative_prompt,
                        nn::NoiseSource& noise, const Progress& progress = {}) const;
  // Stage 1: a fixed mask (1, 3 or 4 channels; ≥ 128 is repainted), already dilated as the caller wants.
  InpaintedView masked(const Image8& view, const Image8& mask, const std::string& prompt,
                       const std::string& negative_prompt, nn::NoiseSource& noise, const Progress& progress = {}) const;

  // The positions dynamic() would use for `prompt` (throws genzi::Error when the prompt names no person and no
  // token indices were given).
  std::vector<std::int64_t> token_positions(const std::string& prompt) const;
  const DiffusionInpaintSettings& settings() const { return settings_; }

 private:
  InpaintedView run(const Image8& view, const at::Tensor& mask, const std::string& prompt,
                    const std::string& negative_prompt, nn::NoiseSource& noise, nn::InpaintObserver* observer,
                    const Progress& progress) const;

  nn::StableDiffusionInpaint* pipeline_;
  DiffusionInpaintSettings settings_;
};

}  // namespace genzi::imagine
