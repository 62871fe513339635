#pragma once
// diffusers 0.21.4 StableDiffusionInpaintPipeline for 9-channel UNets (model-facts §1.7–1.8, reference-spec §4):
// prompt + negative prompt under classifier-free guidance, a pure-noise start (strength 1), the masked image
// VAE-encoded by SAMPLING the posterior, the mask nearest-downsampled to the latent size, and a per-step hook that
// may replace the mask (GenZI's dynamic masks), after which the masked image is re-encoded with fresh noise.
#include <ATen/ATen.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "genzi/nn/autoencoder_kl.h"
#include "genzi/nn/clip_text_model.h"
#include "genzi/nn/clip_tokenizer.h"
#include "genzi/nn/scheduler.h"
#include "genzi/nn/unet_2d_condition.h"

namespace genzi::nn {

// Where the pipeline's Gaussian noise comes from. Draw order, as the reference's one generator: the initial
// latents, then the posterior noise of the first masked-image encoding, then one per mask change.
class NoiseSource {
 public:
  virtual ~NoiseSource() = default;
  // Standard normal float32 CPU noise of `shape`; the pipeline moves it to its dtype and device.
  virtual at::Tensor next(at::IntArrayRef shape) = 0;
};

// at::randn from a seeded CPU generator (distributionally, not bitwise, the reference's CUDA generator).
class SeededNoise : public NoiseSource {
 public:
  explicit SeededNoise(std::uint64_t seed);
  at::Tensor next(at::IntArrayRef shape) override;

 private:
  at::Generator generator_;
};

// Hands out given tensors in order (tests replaying a reference's noise); a missing or mis-shaped one throws.
class ReplayNoise : public NoiseSource {
 public:
  explicit ReplayNoise(std::vector<at::Tensor> draws) : draws_(std::move(draws)) {}
  at::Tensor next(at::IntArrayRef shape) override;
  std::size_t consumed() const { return consumed_; }

 private:
  std::vector<at::Tensor> draws_;
  std::size_t consumed_ = 0;
};

// What a step hands its observer.
struct InpaintStep {
  int index = 0;               // 0-based denoising step
  std::int64_t timestep = 0;   // the scheduler timestep of that step
  // The cross-attention maps of this step's UNet call: one [1, side², tokens] head-averaged tensor per
  // cross-attention layer at tokens_side × tokens_side, forward order, the conditional half of the CFG batch.
  // Empty unless the observer wanted attention for this step.
  const std::vector<at::Tensor>& attention;
  const at::Tensor& mask;      // [H, W] binarised mask this step used
};

// Called after every denoising step; the GenZI dynamic-mask rule implements it (in imagine).
class InpaintObserver {
 public:
  virtual ~InpaintObserver() = default;
  // Whether step `index` should capture cross-attention maps (capturing costs a softmax per layer).
  virtual bool wants_attention(int /*index*/) const { return true; }
  // A new [H, W] mask in [0, 1] to use from step index + 1 on, or nothing to keep the current one.
  virtual std::optional<at::Tensor> after_step(const InpaintStep& step) = 0;
};

struct InpaintRequest {
  at::Tensor image;  // [1, 3, H, W] float in [0, 1], H and W multiples of the VAE scale factor
  at::Tensor mask;   // [H, W] float in [0, 1]; >= 0.5 is repainted
  std::string prompt;
  std::string negative_prompt;
  int steps = 50;
  double guidance = 7.5;  // <= 1: no classifier-free guidance (one UNet batch)
  NoiseSource* noise = nullptr;  // required
  InpaintObserver* observer = nullptr;
  std::int64_t tokens_side = 16;  // latent side of the cross-attention layers the observer sees
  std::function<void(int done, int total)> progress;  // after each step
};

struct InpaintResult {
  at::Tensor image;    // [1, 3, H, W] float32 in [0, 1]: clamp(decoded / 2 + 0.5)
  at::Tensor latents;  // the final latents [1, C, H/f, W/f] in the pipeline dtype
  std::vector<at::Tensor> masks;  // the binarised [H, W] mask each step used
};

struct InpaintOptions {
  std::string scheduler = "dpm_solver_multistep";  // or "ddim"
  at::ScalarType dtype = at::kFloat;
  std::string variant;  // weight file variant of unet/ and vae/ ("fp16"), empty for the main files
  at::Device device = at::kCPU;
};

class StableDiffusionInpaint {
 public:
  // A diffusers pipeline folder whose model_index.json names StableDiffusionInpaintPipeline and whose UNet takes
  // 9 input channels (latents, mask, masked-image latents).
  static StableDiffusionInpaint load(const std::filesystem::path& root, const InpaintOptions& options = {});

  // 2^(VAE levels − 1), as diffusers computes vae_scale_factor.
  std::int64_t vae_scale_factor() const { return vae_scale_factor_; }
  // last_hidden_state of the padded prompt: [1, 77, D].
  at::Tensor encode_text(const std::string& text) const;
  const ClipTokenizer& tokenizer() const { return *tokenizer_; }
  const std::filesystem::path& root() const { return root_; }
  const InpaintOptions& options() const { return options_; }
  const UNet2DCondition& unet() const { return *unet_; }
  const AutoencoderKL& vae() const { return *vae_; }

  // Runs the whole denoising loop; the scheduler state is reset by each call.
  InpaintResult run(const InpaintRequest& request);

 private:
  StableDiffusionInpaint() = default;
  at::Tensor masked_image_latents(const at::Tensor& image, const at::Tensor& mask, NoiseSource& noise) const;
  at::Tensor mask_latents(const at::Tensor& mask) const;

  std::filesystem::path root_;
  InpaintOptions options_;
  std::optional<ClipTokenizer> tokenizer_;
  std::optional<ClipTextModel> text_encoder_;
  std::optional<UNet2DCondition> unet_;
  std::optional<AutoencoderKL> vae_;
  std::unique_ptr<Scheduler> scheduler_;
  std::int64_t vae_scale_factor_ = 8;
};

}  // namespace genzi::nn
