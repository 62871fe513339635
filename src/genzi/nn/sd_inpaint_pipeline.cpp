#include "genzi/nn/sd_inpaint_pipeline.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <utility>

#include "genzi/core/error.h"
#include "genzi/nn/json_config.h"
#include "genzi/nn/model_folder.h"

namespace genzi::nn {
namespace fs = std::filesystem;

namespace {

constexpr const char* kPipelineClass = "StableDiffusionInpaintPipeline";

std::string shape_text(at::IntArrayRef shape) { return fmt::format("[{}]", fmt::join(shape, ", ")); }

// diffusers' mask_processor (do_binarize): < 0.5 -> 0, >= 0.5 -> 1, as a [1, 1, H, W] float32 tensor.
at::Tensor binarised_mask(const at::Tensor& mask, std::int64_t height, std::int64_t width, const std::string& field) {
  require(mask.defined() && mask.dim() == 2 && mask.size(0) == height && mask.size(1) == width,
          "inpainting mask has the wrong shape",
          {.field = field, .value = mask.defined() ? shape_text(mask.sizes()) : "undefined",
           .expected = fmt::format("[{}, {}], the image's size", height, width)});
  const at::Tensor values = mask.to(at::kCPU, at::kFloat);
  require(values.min().item<double>() >= 0.0 && values.max().item<double>() <= 1.0, "inpainting mask outside [0, 1]",
          {.field = field, .expected = "values in [0, 1] (1 = repaint)"});
  return (values >= 0.5).to(at::kFloat);
}

}  // namespace

SeededNoise::SeededNoise(std::uint64_t seed) : generator_(at::make_generator<at::CPUGeneratorImpl>(seed)) {}

at::Tensor SeededNoise::next(at::IntArrayRef shape) {
  return at::randn(shape, generator_, at::TensorOptions().dtype(at::kFloat));
}

at::Tensor ReplayNoise::next(at::IntArrayRef shape) {
  require(consumed_ < draws_.size(), "replayed noise exhausted",
          {.field = "noise draw", .value = fmt::format("draw {}", consumed_ + 1),
           .expected = fmt::format("at most {} draws", draws_.size())});
  const at::Tensor& draw = draws_[consumed_];
  require(draw.sizes() == shape, "replayed noise has the wrong shape",
          {.field = fmt::format("noise draw {}", consumed_ + 1), .value = shape_text(draw.sizes()),
           .expected = shape_text(shape)});
  ++consumed_;
  return draw.to(at::kCPU, at::kFloat);
}

StableDiffusionInpaint StableDiffusionInpaint::load(const fs::path& root, const InpaintOptions& options) {
  const PipelineFolder folder = open_pipeline_folder(root);
  require(folder.pipeline_class == kPipelineClass, "not an inpainting pipeline folder",
          {.file = folder.index.file().string(), .field = "_class_name", .value = folder.pipeline_class,
           .expected = kPipelineClass});

  // The channel check comes before any weights are read, so a text-to-image UNet fails fast and by name.
  const fs::path unet_dir = folder.component("unet");
  const JsonConfig unet_json = read_json_config(unet_dir / "config.json");
  const auto in_channels = unet_json.get<std::int64_t>("in_channels", 4);
  require(in_channels == 9, "the inpainting pipeline needs a 9-channel unet",
          {.file = unet_json.file().string(), .field = "in_channels", .value = std::to_string(in_channels),
           .expected = "9 (noisy latents 4 + mask 1 + masked-image latents 4)"});

  StableDiffusionInpaint pipe;
  pipe.root_ = root;
  pipe.options_ = options;
  pipe.tokenizer_.emplace(ClipTokenizer::load(folder.component("tokenizer")));
  pipe.text_encoder_.emplace(load_clip_text_model(folder.component("text_encoder"), options.dtype, options.device));
  pipe.unet_.emplace(load_unet_2d_condition(unet_dir, options.dtype, options.variant, options.device));
  pipe.vae_.emplace(load_autoencoder_kl(folder.component("vae"), options.dtype, options.variant, options.device));
  pipe.scheduler_ = load_scheduler(folder.component("scheduler") / "scheduler_config.json", options.scheduler);

  const AutoencoderKlConfig& vae = pipe.vae_->config();
  pipe.vae_scale_factor_ = std::int64_t{1} << (vae.block_out_channels.size() - 1);
  require(2 * vae.latent_channels + 1 == in_channels, "unet input channels do not fit the vae",
          {.file = unet_json.file().string(), .field = "in_channels", .value = std::to_string(in_channels),
           .expected = fmt::format("2 * latent_channels + 1 = {}", 2 * vae.latent_channels + 1)});
  require(pipe.unet_->config().out_channels == vae.latent_channels, "unet output channels do not fit the vae",
          {.file = unet_json.file().string(), .field = "out_channels",
           .value = std::to_string(pipe.unet_->config().out_channels),
           .expected = std::to_string(vae.latent_channels)});
  return pipe;
}

at::Tensor StableDiffusionInpaint::encode_text(const std::string& text) const {
  const std::vector<std::int64_t> ids = tokenizer_->encode_padded(text);
  const at::Tensor input = at::tensor(ids, at::TensorOptions().dtype(at::kLong))
                               .reshape({1, static_cast<std::int64_t>(ids.size())})
                               .to(options_.device);
  return text_encoder_->forward(input).last_hidden_state;
}

at::Tensor StableDiffusionInpaint::masked_image_latents(const at::Tensor& image, const at::Tensor& mask,
                                                        NoiseSource& noise) const {
  const at::Tensor masked = (image * (mask < 0.5)).to(options_.device, options_.dtype);
  const std::int64_t f = vae_scale_factor_;
  const at::Tensor draw = noise.next({1, vae_->config().latent_channels, image.size(2) / f, image.size(3) / f});
  return vae_->encode_to_latents(masked, draw.to(options_.device, options_.dtype));
}

at::Tensor StableDiffusionInpaint::mask_latents(const at::Tensor& mask) const {
  const std::int64_t f = vae_scale_factor_;
  return at::upsample_nearest2d(mask, {mask.size(2) / f, mask.size(3) / f}).to(options_.device, options_.dtype);
}

InpaintResult StableDiffusionInpaint::run(const InpaintRequest& request) {
  const at::Tensor& image = request.image;
  require(image.defined() && image.dim() == 4 && image.size(0) == 1 && image.size(1) == 3,
          "inpainting image has the wrong shape",
          {.field = "image", .value = image.defined() ? shape_text(image.sizes()) : "undefined",
           .expected = "[1, 3, H, W]"});
  const std::int64_t height = image.size(2), width = image.size(3), f = vae_scale_factor_;
  require(height % f == 0 && width % f == 0 && height > 0 && width > 0, "image size is not a multiple of the vae scale",
          {.field = "image", .value = fmt::format("{}x{}", width, height),
           .expected = fmt::format("width and height multiples of {}", f)});
  require(request.noise != nullptr, "inpainting needs a noise source", {.field = "noise"});
  require(request.steps >= 1, "inpainting needs at least one step",
          {.field = "steps", .value = std::to_string(request.steps), .expected = ">= 1"});
  require(std::isfinite(request.guidance), "guidance scale is not finite", {.field = "guidance"});
  require(request.tokens_side >= 1, "attention side must be positive",
          {.field = "tokens_side", .value = std::to_string(request.tokens_side)});
  const at::Tensor pixels = image.to(at::kCPU, at::kFloat);
  require(pixels.min().item<double>() >= 0.0 && pixels.max().item<double>() <= 1.0, "inpainting image outside [0, 1]",
          {.field = "image", .expected = "values in [0, 1]"});

  NoiseSource& noise = *request.noise;
  const bool guided = request.guidance > 1.0;
  const at::Tensor init_image = pixels * 2.0 - 1.0;  // VaeImageProcessor.normalize, in float32 as diffusers

  // diffusers encodes the two prompts one at a time, then stacks [negative, positive].
  at::Tensor text = encode_text(request.prompt);
  if (guided) text = at::cat({encode_text(request.negative_prompt), text});

  scheduler_->set_timesteps(request.steps);
  const std::vector<std::int64_t> timesteps = scheduler_->timesteps();

  const std::int64_t channels = vae_->config().latent_channels;
  at::Tensor latents = noise.next({1, channels, height / f, width / f}).to(options_.device, options_.dtype) *
                       scheduler_->init_noise_sigma();

  at::Tensor mask = binarised_mask(request.mask, height, width, "mask").reshape({1, 1, height, width});
  at::Tensor mask_lat = mask_latents(mask);
  at::Tensor masked_lat = masked_image_latents(init_image, mask, noise);
  const auto for_batch = [guided](const at::Tensor& t) { return guided ? at::cat({t, t}) : t; };

  InpaintResult result;
  const int total = static_cast<int>(timesteps.size());
  for (int i = 0; i < total; ++i) {
    const std::int64_t t = timesteps[static_cast<std::size_t>(i)];
    const at::Tensor current_mask = mask.reshape({height, width});
    result.masks.push_back(current_mask);

    const at::Tensor model_input = at::cat(
        {scheduler_->scale_model_input(for_batch(latents), t), for_batch(mask_lat), for_batch(masked_lat)}, 1);
    const bool capture_attention = request.observer != nullptr && request.observer->wants_attention(i);
    CrossAttentionCapture capture{.tokens_side = request.tokens_side, .maps = {}};
    at::Tensor eps = unet_->forward(model_input, t, text, capture_attention ? &capture : nullptr);
    if (guided) {
      const auto halves = eps.chunk(2);
      eps = halves[0] + request.guidance * (halves[1] - halves[0]);
    }
    latents = scheduler_->step(eps, t, latents);

    if (request.observer != nullptr) {
      std::vector<at::Tensor> maps;
      maps.reserve(capture.maps.size());
      for (const at::Tensor& layer : capture.maps) maps.push_back(guided ? layer.narrow(0, 1, 1) : layer);
      const InpaintStep step{.index = i, .timestep = t, .attention = maps, .mask = current_mask};
      if (std::optional<at::Tensor> next = request.observer->after_step(step)) {
        // The reference recomputes the masked image from the ORIGINAL image and re-encodes it with fresh noise.
        mask = binarised_mask(*next, height, width, fmt::format("mask returned after step {}", i))
                   .reshape({1, 1, height, width});
        mask_lat = mask_latents(mask);
        masked_lat = masked_image_latents(init_image, mask, noise);
      }
    }
    if (request.progress) request.progress(i + 1, total);
  }

  result.latents = latents;
  result.image = (vae_->decode(latents) / 2.0 + 0.5).clamp(0.0, 1.0).to(at::kCPU, at::kFloat);
  return result;
}

}  // namespace genzi::nn
