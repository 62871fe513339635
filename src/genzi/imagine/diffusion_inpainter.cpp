#include "genzi/imagine/diffusion_inpainter.h"

#include <torch/types.h>

#include "genzi/core/error.h"
#include "genzi/imagine/dynamic_mask_observer.h"
#include "genzi/imagine/inpaint_masks.h"

namespace genzi::imagine {

DiffusionInpainter::DiffusionInpainter(nn::StableDiffusionInpaint& pipeline, DiffusionInpaintSettings settings)
    : pipeline_(&pipeline), settings_(std::move(settings)) {
  require(settings_.record_mask_every >= 1, "the mask recording interval must be positive",
          {.field = "record_mask_every", .value = std::to_string(settings_.record_mask_every), .expected = ">= 1"});
  require(settings_.dynamic.start >= 0 && settings_.dynamic.stop >= settings_.dynamic.start,
          "the dynamic mask steps are out of order",
          {.field = "dynamic_mask_stop", .value = std::to_string(settings_.dynamic.stop),
           .expected = ">= dynamic_mask_start (" + std::to_string(settings_.dynamic.start) + ")"});
}

std::vector<std::int64_t> DiffusionInpainter::token_positions(const std::string& prompt) const {
  const nn::ClipTokenizer& tokenizer = pipeline_->tokenizer();
  if (settings_.token_indices.empty()) return human_token_positions(tokenizer, prompt);
  // §4.3: n_tok counts BOS and EOS of the unpadded (but truncated) encoding.
  const auto content = std::int64_t(std::min(tokenizer.encode(prompt).size(), tokenizer.model_max_length() - 2));
  return resolve_token_indices(settings_.token_indices, content + 2);
}

InpaintedView DiffusionInpainter::dynamic(const Image8& view, const std::string& prompt,
                                          const std::string& negative_prompt, nn::NoiseSource& noise,
                                          const Progress& progress) const {
  require(view.width == view.height, "dynamic masks need a square image",
          {.field = "image", .value = std::to_string(view.width) + "x" + std::to_string(view.height),
           .expected = "width = height (the reference inpaints 512 × 512 views)"});
  std::vector<std::int64_t> positions = token_positions(prompt);
  DynamicMaskObserver observer(settings_.dynamic, positions, view.height, view.width);
  InpaintedView out = run(view, torch::zeros({view.height, view.width}), prompt, negative_prompt, noise, &observer,
                          progress);
  out.token_positions = std::move(positions);
  return out;
}

InpaintedView DiffusionInpainter::masked(const Image8& view, const Image8& mask, const std::string& prompt,
                                         const std::string& negative_prompt, nn::NoiseSource& noise,
                                         const Progress& progress) const {
  require(mask.width == view.width && mask.height == view.height, "the mask and the image differ in size",
          {.field = "mask", .value = std::to_string(mask.width) + "x" + std::to_string(mask.height),
           .expected = std::to_string(view.width) + "x" + std::to_string(view.height)});
  return run(view, mask_tensor(mask), prompt, negative_prompt, noise, nullptr, progress);
}

InpaintedView DiffusionInpainter::run(const Image8& view, const at::Tensor& mask, const std::string& prompt,
                                      const std::string& negative_prompt, nn::NoiseSource& noise,
                                      nn::InpaintObserver* observer, const Progress& progress) const {
  const std::int64_t scale = pipeline_->vae_scale_factor();
  require(view.width > 0 && view.height > 0 && view.width % scale == 0 && view.height % scale == 0,
          "the image size is not a multiple of the VAE's scale factor",
          {.field = "image", .value = std::to_string(view.width) + "x" + std::to_string(view.height),
           .expected = "width and height multiples of " + std::to_string(scale)});
  nn::InpaintRequest request{.image = rgb_tensor(view), .mask = mask, .prompt = prompt,
                             .negative_prompt = negative_prompt, .steps = settings_.steps,
                             .guidance = settings_.guidance, .noise = &noise, .observer = observer,
                             .tokens_side = settings_.attention_side > 0 ? settings_.attention_side
                                                                         : std::max<std::int64_t>(1, view.height / 32),
                             .progress = progress};
  const nn::InpaintResult result = pipeline_->run(request);
  InpaintedView out;
  out.image = rgb_image(result.image);
  out.mask = mask_image(result.masks.back());
  for (std::size_t step = 0; step < result.masks.size(); step += std::size_t(settings_.record_mask_every)) {
    out.step_masks.emplace_back(int(step), latent_mask_image(result.masks[step], scale));
  }
  return out;
}

}  // namespace genzi::imagine
