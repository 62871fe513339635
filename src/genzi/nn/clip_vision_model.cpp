#include "genzi/nn/clip_vision_model.h"

#include <utility>

#include "genzi/core/error.h"

namespace genzi::nn {

ClipVisionConfig clip_vision_config_from_json(const JsonConfig& json) {
  ClipVisionConfig c;
  read_clip_encoder_shape(json, c);
  c.projection_dim = json.get<std::int64_t>("projection_dim", c.projection_dim);
  c.num_channels = json.get<std::int64_t>("num_channels", c.num_channels);
  c.image_size = json.get<std::int64_t>("image_size", c.image_size);
  c.patch_size = json.get<std::int64_t>("patch_size", c.patch_size);
  require_positive_field(json, "num_channels", c.num_channels);
  require_positive_field(json, "patch_size", c.patch_size);
  require(c.image_size >= c.patch_size, "image_size is smaller than patch_size",
          {.file = json.file().string(), .field = "image_size", .value = std::to_string(c.image_size),
           .expected = ">= patch_size " + std::to_string(c.patch_size)});
  return c;
}

ClipVisionModel::ClipVisionModel(ClipVisionConfig config, Conv2d patch_embedding, at::Tensor class_embedding,
                                 at::Tensor position_embedding, LayerNorm pre_layrnorm, ClipEncoder encoder,
                                 LayerNorm post_layernorm)
    : config_(config),
      patch_embedding_(std::move(patch_embedding)),
      class_embedding_(std::move(class_embedding)),
      position_embedding_(std::move(position_embedding)),
      pre_layrnorm_(std::move(pre_layrnorm)),
      encoder_(std::move(encoder)),
      post_layernorm_(std::move(post_layernorm)) {}

ClipVisionOutput ClipVisionModel::forward(const at::Tensor& pixel_values) const {
  const std::vector<std::int64_t> expected{pixel_values.dim() > 0 ? pixel_values.size(0) : 1, config_.num_channels,
                                           config_.image_size, config_.image_size};
  require(pixel_values.dim() == 4 && pixel_values.sizes().vec() == expected, "CLIP pixel values have the wrong shape",
          {.field = "pixel_values", .value = shape_list_text(pixel_values.sizes().vec()),
           .expected = shape_list_text(expected)});
  const std::int64_t batch = pixel_values.size(0);
  const at::Tensor patches = patch_embedding_(pixel_values.to(patch_embedding_.weight.scalar_type()))
                                 .flatten(2)
                                 .transpose(1, 2);  // [B, patches, D]
  const at::Tensor class_token = class_embedding_.expand({batch, 1, -1});
  const at::Tensor embeddings = at::cat({class_token, patches}, 1) + position_embedding_.unsqueeze(0);
  const at::Tensor last_hidden_state = encoder_(pre_layrnorm_(embeddings), /*causal=*/false);
  return {.last_hidden_state = last_hidden_state, .pooler_output = post_layernorm_(last_hidden_state.select(1, 0))};
}

ClipVisionModel load_clip_vision_transformer(Weights& weights, const std::string& prefix,
                                             const ClipVisionConfig& config) {
  const std::int64_t d = config.hidden_size;
  weights.ignore(prefix + "embeddings.position_ids");
  Conv2d patch_embedding = load_conv2d(weights, prefix + "embeddings.patch_embedding", config.num_channels, d,
                                       config.patch_size, config.patch_size, 0, /*bias=*/false);
  at::Tensor class_embedding = weights.take(prefix + "embeddings.class_embedding", {d});
  at::Tensor position_embedding = weights.take(prefix + "embeddings.position_embedding.weight", {config.num_positions(), d});
  LayerNorm pre_layrnorm = load_layer_norm(weights, prefix + "pre_layrnorm", d, config.layer_norm_eps);
  ClipEncoder encoder = load_clip_encoder(weights, prefix + "encoder", config);
  LayerNorm post_layernorm = load_layer_norm(weights, prefix + "post_layernorm", d, config.layer_norm_eps);
  return ClipVisionModel(config, std::move(patch_embedding), std::move(class_embedding), std::move(position_embedding),
                         std::move(pre_layrnorm), std::move(encoder), std::move(post_layernorm));
}

}  // namespace genzi::nn
