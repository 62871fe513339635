#pragma once
// The reference's dynamic masks (spec §4.4–4.5) as an observer of the inpainting loop: after each step in
// [start, stop) the mask becomes the top quantile of where the human tokens' cross-attention falls.
#include <ATen/ATen.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "genzi/imagine/dynamic_mask.h"
#include "genzi/nn/clip_tokenizer.h"
#include "genzi/nn/sd_inpaint_pipeline.h"

namespace genzi::imagine {

class DynamicMaskObserver : public nn::InpaintObserver {
 public:
  // token_positions: positions in the padded prompt (see human_token_positions); height × width: the image.
  DynamicMaskObserver(DynamicMaskSettings settings, std::vector<std::int64_t> token_positions, std::int64_t height,
                      std::int64_t width);

  bool wants_attention(int index) const override { return index < settings_.stop; }
  std::optional<at::Tensor> after_step(const nn::InpaintStep& step) override;

 private:
  DynamicMaskSettings settings_;
  std::vector<std::int64_t> token_positions_;
  std::int64_t height_;
  std::int64_t width_;
  std::vector<double> thresholds_;     // one quantile level per updating step
  std::vector<at::Tensor> step_maps_;  // [side, side, |tokens|] for steps 0..
};

// The words the reference's prompts use for the person ("a woman, sitting on ..."): the first of them the prompt
// contains gives the token positions (every token of every occurrence, in the padded prompt). Throws
// genzi::Error, naming `field`, when none occurs.
std::vector<std::int64_t> human_token_positions(const nn::ClipTokenizer& tokenizer, const std::string& prompt,
                                                const std::string& field = "prompt");

}  // namespace genzi::imagine
