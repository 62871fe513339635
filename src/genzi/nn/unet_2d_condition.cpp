#include "genzi/nn/unet_2d_condition.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "genzi/nn/model_folder.h"

namespace genzi::nn {
namespace {

const std::vector<std::string> default_down_blocks = {"CrossAttnDownBlock2D", "CrossAttnDownBlock2D",
                                                      "CrossAttnDownBlock2D", "DownBlock2D"};
const std::vector<std::string> default_up_blocks = {"UpBlock2D", "CrossAttnUpBlock2D", "CrossAttnUpBlock2D",
                                                    "CrossAttnUpBlock2D"};
const std::string sd_only = " (genzi implements the Stable Diffusion UNet only)";

// A field that selects a diffusers feature genzi lacks must be absent or null.
void require_unset(const JsonConfig& config, const std::string& field) {
  require(!config.has(field), "unsupported UNet option", {.file = config.file().string(), .field = field,
                                                          .value = config.json().at(field).dump(),
                                                          .expected = "null" + sd_only});
}

template <typename T>
void require_value(const JsonConfig& config, const std::string& field, const T& supported, const std::string& expected) {
  if (config.has(field) && config.get<T>(field, supported) != supported) {
    throw Error("unsupported UNet option", {.file = config.file().string(), .field = field,
                                            .value = config.json().at(field).dump(), .expected = expected + sd_only});
  }
}

// diffusers accepts a field explicitly set to null that genzi's JsonConfig would read as "use the default".
void require_not_null(const JsonConfig& config, const std::string& field, const std::string& expected) {
  const auto it = config.json().find(field);
  require(it == config.json().end() || !it->is_null(), "unsupported UNet option",
          {.file = config.file().string(), .field = field, .value = "null", .expected = expected + sd_only});
}

// Block types, with diffusers' "UNetRes" prefix removed; anything but the two supported names is refused.
std::vector<std::string> block_types(const JsonConfig& config, const std::string& field,
                                     const std::vector<std::string>& fallback, const std::string& cross,
                                     const std::string& plain) {
  std::vector<std::string> types = config.get(field, fallback);
  for (std::string& type : types) {
    if (type.rfind("UNetRes", 0) == 0) type = type.substr(7);
    require(type == cross || type == plain, "unsupported UNet block type",
            {.file = config.file().string(), .field = field, .value = type, .expected = cross + " or " + plain});
  }
  return types;
}

std::vector<std::int64_t> per_block(const JsonConfig& config, const std::string& field, std::size_t count, int fallback) {
  const std::vector<int> values = config.get_int_list(field, count, std::vector<int>(count, fallback));
  for (const int value : values) {
    require(value > 0, "UNet config value must be positive",
            {.file = config.file().string(), .field = field, .value = std::to_string(value), .expected = "> 0"});
  }
  return {values.begin(), values.end()};
}

template <typename T>
std::vector<T> reversed(std::vector<T> values) {
  std::reverse(values.begin(), values.end());
  return values;
}

}  // namespace

UNet2DConditionConfig read_unet_config(const JsonConfig& config) {
  const std::string file = config.file().string();
  require_value<std::string>(config, "_class_name", "UNet2DConditionModel", "UNet2DConditionModel");
  // diffusers 0.21 refuses num_attention_heads outright (attention_head_dim holds the head count instead).
  require_unset(config, "num_attention_heads");
  for (const char* field : {"class_embed_type", "num_class_embeds", "addition_embed_type", "encoder_hid_dim",
                            "encoder_hid_dim_type", "time_embedding_act_fn", "timestep_post_act", "time_cond_proj_dim",
                            "cross_attention_norm"}) {
    require_unset(config, field);
  }
  require_value(config, "dual_cross_attention", false, "false");
  require_value(config, "class_embeddings_concat", false, "false");
  require_value<std::string>(config, "time_embedding_type", "positional", "\"positional\"");
  require_value<std::string>(config, "resnet_time_scale_shift", "default", "\"default\"");
  require_value<std::string>(config, "attention_type", "default", "\"default\"");
  require_value<std::string>(config, "mid_block_type", "UNetMidBlock2DCrossAttn", "\"UNetMidBlock2DCrossAttn\"");
  require_not_null(config, "mid_block_type", "\"UNetMidBlock2DCrossAttn\"");
  require_not_null(config, "norm_num_groups", "an integer");
  require_value(config, "mid_block_scale_factor", 1.0, "1");
  require_value(config, "downsample_padding", 1, "1");
  if (config.has("only_cross_attention")) {
    const nlohmann::json& value = config.json().at("only_cross_attention");
    const bool all_false = value.is_boolean() ? !value.get<bool>()
                           : value.is_array() && std::all_of(value.begin(), value.end(), [](const nlohmann::json& v) {
                               return v.is_boolean() && !v.get<bool>();
                             });
    require(all_false, "unsupported UNet option",
            {.file = file, .field = "only_cross_attention", .value = value.dump(), .expected = "false" + sd_only});
  }

  UNet2DConditionConfig c;
  c.down_block_types = block_types(config, "down_block_types", default_down_blocks, "CrossAttnDownBlock2D", "DownBlock2D");
  c.up_block_types = block_types(config, "up_block_types", default_up_blocks, "CrossAttnUpBlock2D", "UpBlock2D");
  const std::size_t levels = c.down_block_types.size();
  require(levels > 0 && c.up_block_types.size() == levels, "the UNet needs as many up blocks as down blocks",
          {.file = file, .field = "up_block_types", .value = std::to_string(c.up_block_types.size()),
           .expected = fmt::format("{} entries, one per down block", levels)});
  const std::vector<int> channels = config.get_int_list("block_out_channels", levels, {320, 640, 1280, 1280});
  c.block_out_channels.assign(channels.begin(), channels.end());
  c.in_channels = config.get<std::int64_t>("in_channels", 4);
  c.out_channels = config.get<std::int64_t>("out_channels", 4);
  c.center_input_sample = config.get("center_input_sample", false);
  c.flip_sin_to_cos = config.get("flip_sin_to_cos", true);
  c.freq_shift = config.get("freq_shift", 0.0);
  c.layers_per_block = per_block(config, "layers_per_block", levels, 2);
  c.attention_heads = per_block(config, "attention_head_dim", levels, 8);
  c.cross_attention_dim = per_block(config, "cross_attention_dim", levels, 1280);
  c.transformer_layers_per_block = per_block(config, "transformer_layers_per_block", levels, 1);
  c.use_linear_projection = config.get("use_linear_projection", false);
  c.upcast_attention = config.get("upcast_attention", false);
  c.norm_num_groups = config.get<std::int64_t>("norm_num_groups", 32);
  c.norm_eps = config.get("norm_eps", 1e-5);
  c.activation = activation_from_name(config.get<std::string>("act_fn", "silu"), file, "act_fn");
  c.time_embed_dim = config.get<std::int64_t>("time_embedding_dim", 4 * c.block_out_channels[0]);
  c.conv_in_kernel = config.get<std::int64_t>("conv_in_kernel", 3);
  c.conv_out_kernel = config.get<std::int64_t>("conv_out_kernel", 3);
  for (const char* field : {"conv_in_kernel", "conv_out_kernel"}) {
    const std::int64_t kernel = config.get<std::int64_t>(field, 3);
    require(kernel > 0 && kernel % 2 == 1, "UNet conv kernel must be odd",
            {.file = file, .field = field, .value = std::to_string(kernel), .expected = "1, 3, 5, ..."});
  }
  for (std::size_t i = 0; i < levels; ++i) {
    require(c.block_out_channels[i] >= c.attention_heads[i], "a UNet level has more attention heads than channels",
            {.file = file, .field = "attention_head_dim", .value = std::to_string(c.attention_heads[i]),
             .expected = fmt::format("at most block_out_channels[{}] = {}", i, c.block_out_channels[i])});
  }
  return c;
}

at::Tensor timestep_embedding(const at::Tensor& timesteps, std::int64_t dim, bool flip_sin_to_cos, double freq_shift) {
  require(timesteps.dim() == 1, "timesteps must be a 1-d tensor", {.value = std::to_string(timesteps.dim()) + "-d"});
  const std::int64_t half = dim / 2;
  at::Tensor exponent = at::arange(0, half, at::TensorOptions().dtype(at::kFloat).device(timesteps.device())) *
                        -std::log(10000.0);
  exponent = exponent / (static_cast<double>(half) - freq_shift);
  at::Tensor emb = timesteps.unsqueeze(1).to(at::kFloat) * at::exp(exponent).unsqueeze(0);
  emb = at::cat({at::sin(emb), at::cos(emb)}, -1);
  if (flip_sin_to_cos) emb = at::cat({emb.slice(1, half), emb.slice(1, 0, half)}, -1);
  if (dim % 2 == 1) emb = at::constant_pad_nd(emb, {0, 1, 0, 0}, 0);
  return emb;
}

UNet2DCondition::UNet2DCondition(UNet2DConditionConfig config, Weights& weights) : config_(std::move(config)) {
  const UNet2DConditionConfig& c = config_;
  const std::size_t levels = c.block_out_channels.size();
  const std::int64_t temb = c.time_embed_dim;
  const auto resnet = [&](const std::string& prefix, std::int64_t in, std::int64_t out) {
    return load_resnet_block(weights, prefix, {.in = in, .out = out, .temb_channels = temb, .groups = c.norm_num_groups,
                                               .eps = c.norm_eps, .activation = c.activation});
  };
  const auto transformer = [&](const std::string& prefix, std::int64_t channels, std::int64_t heads,
                               std::int64_t cross_dim, std::int64_t layers) {
    return load_transformer_2d(weights, prefix, {.channels = channels, .heads = heads, .head_dim = channels / heads,
                                                 .cross_attention_dim = cross_dim, .layers = layers,
                                                 .groups = c.norm_num_groups,
                                                 .linear_projection = c.use_linear_projection,
                                                 .upcast_attention = c.upcast_attention});
  };

  conv_in_ = load_conv2d(weights, "conv_in", c.in_channels, c.block_out_channels[0], c.conv_in_kernel, 1,
                         (c.conv_in_kernel - 1) / 2);
  time_linear_1_ = load_linear(weights, "time_embedding.linear_1", c.block_out_channels[0], temb);
  time_linear_2_ = load_linear(weights, "time_embedding.linear_2", temb, temb);

  std::int64_t output = c.block_out_channels[0];
  for (std::size_t i = 0; i < levels; ++i) {
    const std::string prefix = fmt::format("down_blocks.{}", i);
    const std::int64_t input = output;
    output = c.block_out_channels[i];
    UNetDownBlock block;
    for (std::int64_t j = 0; j < c.layers_per_block[i]; ++j) {
      block.resnets.push_back(resnet(fmt::format("{}.resnets.{}", prefix, j), j == 0 ? input : output, output));
      if (c.down_block_types[i] == "CrossAttnDownBlock2D") {
        block.attentions.push_back(transformer(fmt::format("{}.attentions.{}", prefix, j), output, c.attention_heads[i],
                                               c.cross_attention_dim[i], c.transformer_layers_per_block[i]));
      }
    }
    if (i + 1 < levels) block.downsampler = load_downsample(weights, prefix + ".downsamplers.0", output, false);
    down_blocks_.push_back(std::move(block));
  }

  const std::int64_t deepest = c.block_out_channels.back();
  mid_block_.resnets.push_back(resnet("mid_block.resnets.0", deepest, deepest));
  mid_block_.attentions.push_back(transformer("mid_block.attentions.0", deepest, c.attention_heads.back(),
                                              c.cross_attention_dim.back(), c.transformer_layers_per_block.back()));
  mid_block_.resnets.push_back(resnet("mid_block.resnets.1", deepest, deepest));

  const std::vector<std::int64_t> channels = reversed(c.block_out_channels), heads = reversed(c.attention_heads),
                                  layers = reversed(c.layers_per_block), cross = reversed(c.cross_attention_dim),
                                  transformer_layers = reversed(c.transformer_layers_per_block);
  output = channels[0];
  for (std::size_t i = 0; i < levels; ++i) {
    const std::string prefix = fmt::format("up_blocks.{}", i);
    const std::int64_t previous = output;
    output = channels[i];
    const std::int64_t input = channels[std::min(i + 1, levels - 1)];
    const std::int64_t count = layers[i] + 1;
    UNetUpBlock block;
    for (std::int64_t j = 0; j < count; ++j) {
      const std::int64_t skip = j == count - 1 ? input : output;
      block.resnets.push_back(resnet(fmt::format("{}.resnets.{}", prefix, j), (j == 0 ? previous : output) + skip, output));
      if (c.up_block_types[i] == "CrossAttnUpBlock2D") {
        block.attentions.push_back(transformer(fmt::format("{}.attentions.{}", prefix, j), output, heads[i], cross[i],
                                               transformer_layers[i]));
      }
    }
    if (i + 1 < levels) block.upsampler = load_upsample(weights, prefix + ".upsamplers.0", output);
    up_blocks_.push_back(std::move(block));
  }

  conv_norm_out_ = load_group_norm(weights, "conv_norm_out", c.block_out_channels[0], c.norm_num_groups, c.norm_eps);
  conv_out_ = load_conv2d(weights, "conv_out", c.block_out_channels[0], c.out_channels, c.conv_out_kernel, 1,
                          (c.conv_out_kernel - 1) / 2);
}

void UNet2DCondition::set_max_score_bytes(std::int64_t bytes) {
  for (UNetDownBlock& block : down_blocks_) {
    for (Transformer2D& attention : block.attentions) attention.max_score_bytes = bytes;
  }
  for (Transformer2D& attention : mid_block_.attentions) attention.max_score_bytes = bytes;
  for (UNetUpBlock& block : up_blocks_) {
    for (Transformer2D& attention : block.attentions) attention.max_score_bytes = bytes;
  }
}

at::Tensor UNet2DCondition::forward(const at::Tensor& sample, std::int64_t timestep,
                                    const at::Tensor& encoder_hidden_states, CrossAttentionCapture* capture) const {
  // diffusers turns a Python int into an int64 tensor on the sample's device.
  return forward(sample, at::full({1}, timestep, at::TensorOptions().dtype(at::kLong).device(sample.device())),
                 encoder_hidden_states, capture);
}

at::Tensor UNet2DCondition::forward(const at::Tensor& sample, const at::Tensor& timestep,
                                    const at::Tensor& encoder_hidden_states, CrossAttentionCapture* capture) const {
  const UNet2DConditionConfig& c = config_;
  require(sample.dim() == 4 && sample.size(1) == c.in_channels, "UNet sample has the wrong shape",
          {.field = "sample", .value = shape_list_text(sample.sizes().vec()),
           .expected = fmt::format("[B, {}, h, w]", c.in_channels)});
  require(encoder_hidden_states.dim() == 3 && encoder_hidden_states.size(0) == sample.size(0) &&
              encoder_hidden_states.size(2) == c.cross_attention_dim[0],
          "UNet encoder_hidden_states have the wrong shape",
          {.field = "encoder_hidden_states", .value = shape_list_text(encoder_hidden_states.sizes().vec()),
           .expected = fmt::format("[{}, tokens, {}]", sample.size(0), c.cross_attention_dim[0])});
  require(timestep.dim() == 0 || (timestep.dim() == 1 && (timestep.size(0) == 1 || timestep.size(0) == sample.size(0))),
          "UNet timestep must be a scalar or one per batch entry",
          {.field = "timestep", .value = shape_list_text(timestep.sizes().vec())});

  const at::Tensor timesteps = (timestep.dim() == 0 ? timestep.unsqueeze(0) : timestep).to(sample.device()).expand({sample.size(0)});
  const at::Tensor t_emb = timestep_embedding(timesteps, c.block_out_channels[0], c.flip_sin_to_cos, c.freq_shift)
                               .to(sample.scalar_type());
  const at::Tensor emb = time_linear_2_(activate(c.activation, time_linear_1_(t_emb)));
  const at::Tensor& context = encoder_hidden_states;

  at::Tensor h = conv_in_(c.center_input_sample ? 2 * sample - 1.0 : sample);
  std::vector<at::Tensor> skips = {h};
  for (const UNetDownBlock& block : down_blocks_) {
    for (std::size_t j = 0; j < block.resnets.size(); ++j) {
      h = block.resnets[j](h, emb);
      if (!block.attentions.empty()) h = block.attentions[j](h, context, capture);
      skips.push_back(h);
    }
    if (block.downsampler) {
      h = (*block.downsampler)(h);
      skips.push_back(h);
    }
  }

  h = mid_block_.resnets[0](h, emb);
  for (std::size_t j = 0; j < mid_block_.attentions.size(); ++j) {
    h = mid_block_.attentions[j](h, context, capture);
    h = mid_block_.resnets[j + 1](h, emb);
  }

  // A latent not divisible by the total upsampling factor upsamples to each skip's own size.
  const std::int64_t factor = std::int64_t{1} << (up_blocks_.size() - 1);
  const bool forward_upsample_size = sample.size(2) % factor != 0 || sample.size(3) % factor != 0;
  for (const UNetUpBlock& block : up_blocks_) {
    for (std::size_t j = 0; j < block.resnets.size(); ++j) {
      h = at::cat({h, skips.back()}, 1);
      skips.pop_back();
      h = block.resnets[j](h, emb);
      if (!block.attentions.empty()) h = block.attentions[j](h, context, capture);
    }
    if (block.upsampler) {
      std::optional<std::pair<std::int64_t, std::int64_t>> size;
      if (forward_upsample_size) size = std::make_pair(skips.back().size(2), skips.back().size(3));
      h = (*block.upsampler)(h, size);
    }
  }
  return conv_out_(activate(c.activation, conv_norm_out_(h)));
}

UNet2DCondition load_unet_2d_condition(const std::filesystem::path& dir, at::ScalarType dtype, const std::string& variant,
                                       at::Device device) {
  const ModelFiles files = find_model_files(dir, "diffusion_pytorch_model", variant);
  Weights weights(files.weights, dtype, "unet", device);
  UNet2DCondition unet(read_unet_config(files.config), weights);
  weights.finish();
  return unet;
}

}  // namespace genzi::nn
