#include "genzi/nn/autoencoder_kl.h"

#include <cmath>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"
#include "genzi/nn/attention.h"
#include "genzi/nn/model_folder.h"

namespace genzi::nn {
namespace {

// diffusers builds every VAE resnet and norm with eps 1e-6 (Encoder, Decoder, UNetMidBlock2D).
constexpr double kVaeNormEps = 1e-6;

std::vector<std::string> block_types(const JsonConfig& config, const std::string& field, const std::string& only,
                                     std::size_t count) {
  const auto types = config.get<std::vector<std::string>>(field, {only});
  require(types.size() == count, "block types and block_out_channels differ in length",
          {.file = config.file().string(), .field = field, .value = std::to_string(types.size()),
           .expected = std::to_string(count) + " entries, one per block_out_channels entry"});
  for (const std::string& type : types) {
    require(type == only, "unsupported VAE block type",
            {.file = config.file().string(), .field = field, .value = type, .expected = only});
  }
  return types;
}

ResnetBlockShape vae_resnet(const AutoencoderKlConfig& config, std::int64_t in, std::int64_t out) {
  return {.in = in, .out = out, .temb_channels = 0, .groups = config.norm_num_groups, .eps = kVaeNormEps,
          .activation = config.activation};
}

VaeMidAttention load_mid_attention(Weights& weights, const std::string& prefix, std::int64_t channels,
                                   std::int64_t groups) {
  // _convert_deprecated_attention_blocks: checkpoints from before diffusers 0.14 name the projections
  // query / key / value / proj_attn.
  for (const char* part : {".weight", ".bias"}) {
    weights.alias(prefix + ".to_q" + part, prefix + ".query" + part);
    weights.alias(prefix + ".to_k" + part, prefix + ".key" + part);
    weights.alias(prefix + ".to_v" + part, prefix + ".value" + part);
    weights.alias(prefix + ".to_out.0" + part, prefix + ".proj_attn" + part);
  }
  return {.group_norm = load_group_norm(weights, prefix + ".group_norm", channels, groups, kVaeNormEps),
          .to_q = load_linear(weights, prefix + ".to_q", channels, channels),
          .to_k = load_linear(weights, prefix + ".to_k", channels, channels),
          .to_v = load_linear(weights, prefix + ".to_v", channels, channels),
          .to_out = load_linear(weights, prefix + ".to_out.0", channels, channels)};
}

VaeMidBlock load_mid_block(Weights& weights, const std::string& prefix, const AutoencoderKlConfig& config) {
  const std::int64_t channels = config.block_out_channels.back();
  VaeMidBlock block;
  block.first = load_resnet_block(weights, prefix + ".resnets.0", vae_resnet(config, channels, channels));
  if (config.mid_block_add_attention) {
    block.attention = load_mid_attention(weights, prefix + ".attentions.0", channels, config.norm_num_groups);
  }
  block.second = load_resnet_block(weights, prefix + ".resnets.1", vae_resnet(config, channels, channels));
  return block;
}

VaeEncoder load_encoder(Weights& weights, const AutoencoderKlConfig& config) {
  const std::vector<std::int64_t>& channels = config.block_out_channels;
  VaeEncoder encoder;
  encoder.conv_in = load_conv2d(weights, "encoder.conv_in", config.in_channels, channels.front(), 3, 1, 1);
  std::int64_t output = channels.front();
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const std::int64_t input = output;
    output = channels[i];
    const std::string prefix = "encoder.down_blocks." + std::to_string(i);
    VaeDownBlock block;
    for (std::int64_t j = 0; j < config.layers_per_block; ++j) {
      block.resnets.push_back(load_resnet_block(weights, prefix + ".resnets." + std::to_string(j),
                                                vae_resnet(config, j == 0 ? input : output, output)));
    }
    // The encoder's downsamplers pad (0, 1, 0, 1) and convolve unpadded (downsample_padding = 0).
    if (i + 1 < channels.size()) block.downsampler = load_downsample(weights, prefix + ".downsamplers.0", output, true);
    encoder.down_blocks.push_back(std::move(block));
  }
  encoder.mid_block = load_mid_block(weights, "encoder.mid_block", config);
  encoder.conv_norm_out =
      load_group_norm(weights, "encoder.conv_norm_out", channels.back(), config.norm_num_groups, kVaeNormEps);
  encoder.conv_out = load_conv2d(weights, "encoder.conv_out", channels.back(), 2 * config.latent_channels, 3, 1, 1);
  return encoder;
}

VaeDecoder load_decoder(Weights& weights, const AutoencoderKlConfig& config) {
  const std::vector<std::int64_t> channels(config.block_out_channels.rbegin(), config.block_out_channels.rend());
  VaeDecoder decoder;
  decoder.conv_in = load_conv2d(weights, "decoder.conv_in", config.latent_channels, channels.front(), 3, 1, 1);
  decoder.mid_block = load_mid_block(weights, "decoder.mid_block", config);
  std::int64_t output = channels.front();
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const std::int64_t input = output;
    output = channels[i];
    const std::string prefix = "decoder.up_blocks." + std::to_string(i);
    VaeUpBlock block;
    for (std::int64_t j = 0; j < config.layers_per_block + 1; ++j) {
      block.resnets.push_back(load_resnet_block(weights, prefix + ".resnets." + std::to_string(j),
                                                vae_resnet(config, j == 0 ? input : output, output)));
    }
    if (i + 1 < channels.size()) block.upsampler = load_upsample(weights, prefix + ".upsamplers.0", output);
    decoder.up_blocks.push_back(std::move(block));
  }
  decoder.conv_norm_out =
      load_group_norm(weights, "decoder.conv_norm_out", channels.back(), config.norm_num_groups, kVaeNormEps);
  decoder.conv_out = load_conv2d(weights, "decoder.conv_out", channels.back(), config.out_channels, 3, 1, 1);
  return decoder;
}

std::optional<Conv2d> load_optional_conv(Weights& weights, bool present, const std::string& name, std::int64_t channels) {
  if (!present) return std::nullopt;
  return load_conv2d(weights, name, channels, channels, 1);
}

}  // namespace

AutoencoderKlConfig autoencoder_kl_config_from_json(const JsonConfig& config) {
  AutoencoderKlConfig out;
  const std::string file = config.file().string();
  out.in_channels = config.get<int>("in_channels", 3);
  out.out_channels = config.get<int>("out_channels", 3);
  out.latent_channels = config.get<int>("latent_channels", 4);
  const auto channels = config.get<std::vector<int>>("block_out_channels", {64});
  require(!channels.empty(), "block_out_channels is empty", {.file = file, .field = "block_out_channels",
                                                              .expected = "one channel count per block"});
  out.block_out_channels.assign(channels.begin(), channels.end());
  block_types(config, "down_block_types", "DownEncoderBlock2D", channels.size());
  block_types(config, "up_block_types", "UpDecoderBlock2D", channels.size());
  out.layers_per_block = config.get<int>("layers_per_block", 1);
  require(out.layers_per_block >= 1, "layers_per_block must be positive",
          {.file = file, .field = "layers_per_block", .value = std::to_string(out.layers_per_block), .expected = ">= 1"});
  out.norm_num_groups = config.get<int>("norm_num_groups", 32);
  out.activation = activation_from_name(config.get<std::string>("act_fn", "silu"), file, "act_fn");
  out.scaling_factor = config.get<double>("scaling_factor", 0.18215);
  require(out.scaling_factor > 0, "scaling_factor must be positive",
          {.file = file, .field = "scaling_factor", .value = std::to_string(out.scaling_factor), .expected = "> 0"});
  out.use_quant_conv = config.get<bool>("use_quant_conv", true);
  out.use_post_quant_conv = config.get<bool>("use_post_quant_conv", true);
  out.mid_block_add_attention = config.get<bool>("mid_block_add_attention", true);
  return out;
}

at::Tensor GaussianPosterior::sample(const at::Tensor& noise) const {
  require(noise.sizes() == mean.sizes(), "posterior noise has the wrong shape",
          {.field = "noise", .value = shape_text(noise), .expected = shape_text(mean)});
  return mean + std * noise.to(mean.options());
}

at::Tensor VaeMidAttention::operator()(const at::Tensor& x, std::int64_t max_score_bytes) const {
  const std::int64_t batch = x.size(0), channels = x.size(1), height = x.size(2), width = x.size(3);
  // Normalising [B, C, H, W] equals diffusers' norm of the [B, C, H·W] view.
  const at::Tensor tokens = group_norm(x).view({batch, channels, height * width}).transpose(1, 2);
  // One head of every channel: attention_head_dim is the block's channel count.
  const at::Tensor q = to_q(tokens).unsqueeze(1), k = to_k(tokens).unsqueeze(1), v = to_v(tokens).unsqueeze(1);
  // diffusers builds this layer with upcast_softmax only: scores in the weights' dtype, the softmax in float32.
  const AttentionOptions options{.scale = 1.0 / std::sqrt(static_cast<double>(channels)),
                                 .upcast_softmax = true,
                                 .max_score_bytes = max_score_bytes};
  const at::Tensor mixed = attention(q, k, v, options).squeeze(1);
  // residual_connection; rescale_output_factor is 1 in the VAE.
  return to_out(mixed).transpose(1, 2).reshape({batch, channels, height, width}) + x;
}

at::Tensor VaeMidBlock::operator()(const at::Tensor& x, std::int64_t max_score_bytes) const {
  at::Tensor h = first(x);
  if (attention) h = (*attention)(h, max_score_bytes);
  return second(h);
}

at::Tensor VaeEncoder::operator()(const at::Tensor& image, std::int64_t max_score_bytes) const {
  at::Tensor h = conv_in(image);
  for (const VaeDownBlock& block : down_blocks) {
    for (const ResnetBlock2D& resnet : block.resnets) h = resnet(h);
    if (block.downsampler) h = (*block.downsampler)(h);
  }
  h = mid_block(h, max_score_bytes);
  // conv_act is nn.SiLU whatever act_fn says.
  return conv_out(at::silu(conv_norm_out(h)));
}

at::Tensor VaeDecoder::operator()(const at::Tensor& z, std::int64_t max_score_bytes) const {
  at::Tensor h = mid_block(conv_in(z), max_score_bytes);
  for (const VaeUpBlock& block : up_blocks) {
    for (const ResnetBlock2D& resnet : block.resnets) h = resnet(h);
    if (block.upsampler) h = (*block.upsampler)(h);
  }
  return conv_out(at::silu(conv_norm_out(h)));
}

AutoencoderKL::AutoencoderKL(AutoencoderKlConfig config, Weights& weights)
    : config_(std::move(config)),
      dtype_(weights.dtype()),
      encoder_(load_encoder(weights, config_)),
      decoder_(load_decoder(weights, config_)),
      quant_conv_(load_optional_conv(weights, config_.use_quant_conv, "quant_conv", 2 * config_.latent_channels)),
      post_quant_conv_(load_optional_conv(weights, config_.use_post_quant_conv, "post_quant_conv", config_.latent_channels)) {
  weights.finish();
}

GaussianPosterior AutoencoderKL::encode(const at::Tensor& image) const {
  require(image.dim() == 4 && image.size(1) == config_.in_channels, "VAE input has the wrong shape",
          {.field = "image", .value = shape_text(image),
           .expected = "[B, " + std::to_string(config_.in_channels) + ", H, W]"});
  at::Tensor moments = encoder_(image.to(dtype_), max_score_bytes_);
  if (quant_conv_) moments = (*quant_conv_)(moments);
  const auto halves = moments.chunk(2, 1);
  GaussianPosterior posterior;
  posterior.mean = halves[0];
  posterior.logvar = at::clamp(halves[1], -30.0, 20.0);
  posterior.std = at::exp(0.5 * posterior.logvar);
  return posterior;
}

at::Tensor AutoencoderKL::encode_to_latents(const at::Tensor& image, const at::Tensor& noise) const {
  return encode(image).sample(noise) * config_.scaling_factor;
}

at::Tensor AutoencoderKL::decode(const at::Tensor& latents) const { return decode_z(latents / config_.scaling_factor); }

at::Tensor AutoencoderKL::decode_z(const at::Tensor& z) const {
  require(z.dim() == 4 && z.size(1) == config_.latent_channels, "VAE latents have the wrong shape",
          {.field = "latents", .value = shape_text(z),
           .expected = "[B, " + std::to_string(config_.latent_channels) + ", h, w]"});
  at::Tensor h = z.to(dtype_);
  if (post_quant_conv_) h = (*post_quant_conv_)(h);
  return decoder_(h, max_score_bytes_);
}

AutoencoderKL load_autoencoder_kl(const std::filesystem::path& dir, at::ScalarType dtype, const std::string& variant,
                                  at::Device device) {
  const ModelFiles files = find_model_files(dir, "diffusion_pytorch_model", variant);
  AutoencoderKlConfig config = autoencoder_kl_config_from_json(files.config);
  Weights weights(files.weights, dtype, "vae", device);
  return AutoencoderKL(std::move(config), weights);
}

}  // namespace genzi::nn
