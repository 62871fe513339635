#include "genzi/nn/clip_text_model.h"

#include <utility>

#include "genzi/core/error.h"
#include "genzi/nn/model_folder.h"

namespace genzi::nn {
ClipTextConfig clip_text_config_from_json(const JsonConfig& json) {
  ClipTextConfig c;
  read_clip_encoder_shape(json, c);
  c.vocab_size = json.get<std::int64_t>("vocab_size", c.vocab_size);
  c.projection_dim = json.get<std::int64_t>("projection_dim", c.projection_dim);
  c.max_position_embeddings = json.get<std::int64_t>("max_position_embeddings", c.max_position_embeddings);
  require_positive_field(json, "vocab_size", c.vocab_size);
  require_positive_field(json, "max_position_embeddings", c.max_position_embeddings);
  return c;
}

ClipTextModel::ClipTextModel(ClipTextConfig config, at::Tensor token_embedding, at::Tensor position_embedding,
                             ClipEncoder encoder, LayerNorm final_layer_norm)
    : config_(config),
      token_embedding_(std::move(token_embedding)),
      position_embedding_(std::move(position_embedding)),
      encoder_(std::move(encoder)),
      final_layer_norm_(std::move(final_layer_norm)) {}

ClipTextOutput ClipTextModel::forward(const at::Tensor& input_ids) const {
  require(input_ids.dim() == 2 && input_ids.size(1) >= 1 && input_ids.size(1) <= config_.max_position_embeddings,
          "CLIP text input has the wrong shape",
          {.field = "input_ids", .value = shape_list_text(input_ids.sizes().vec()),
           .expected = "[batch, 1.." + std::to_string(config_.max_position_embeddings) + "]"});
  require(!at::isFloatingType(input_ids.scalar_type()) && input_ids.scalar_type() != at::kBool,
          "CLIP text input is not integer ids", {.field = "input_ids", .expected = "an integer tensor"});
  if (input_ids.numel() > 0) {
    const std::int64_t low = input_ids.min().item<std::int64_t>(), high = input_ids.max().item<std::int64_t>();
    require(low >= 0 && high < config_.vocab_size, "CLIP token id outside the vocabulary",
            {.field = "input_ids", .value = std::to_string(low < 0 ? low : high),
             .expected = "0.." + std::to_string(config_.vocab_size - 1)});
  }
  const at::Tensor ids = input_ids.to(at::kLong);
  const std::int64_t length = ids.size(1);
  const at::Tensor embeddings = at::embedding(token_embedding_, ids) + position_embedding_.slice(0, 0, length).unsqueeze(0);
  const at::Tensor last_hidden_state = final_layer_norm_(encoder_(embeddings, /*causal=*/true));
  // transformers casts to int32 before the argmax (for ONNX); the first maximum is the pooled position.
  const at::Tensor eos_positions = ids.to(at::kInt).argmax(-1).to(at::kLong);
  const at::Tensor rows = at::arange(ids.size(0), ids.options());
  return {.last_hidden_state = last_hidden_state, .pooler_output = last_hidden_state.index({rows, eos_positions})};
}

ClipTextModel load_clip_text_transformer(Weights& weights, const std::string& prefix, const ClipTextConfig& config) {
  const std::int64_t d = config.hidden_size;
  weights.ignore(prefix + "embeddings.position_ids");
  at::Tensor token_embedding = weights.take(prefix + "embeddings.token_embedding.weight", {config.vocab_size, d});
  at::Tensor position_embedding =
      weights.take(prefix + "embeddings.position_embedding.weight", {config.max_position_embeddings, d});
  ClipEncoder encoder = load_clip_encoder(weights, prefix + "encoder", config);
  LayerNorm final_layer_norm = load_layer_norm(weights, prefix + "final_layer_norm", d, config.layer_norm_eps);
  return ClipTextModel(config, std::move(token_embedding), std::move(position_embedding), std::move(encoder),
                       std::move(final_layer_norm));
}

ClipTextModel load_clip_text_model(const std::filesystem::path& dir, at::ScalarType dtype, at::Device device) {
  return load_model_folder(dir, "text_encoder", dtype, device, [](const JsonConfig& json, Weights& weights) {
    return load_clip_text_transformer(weights, "text_model.", clip_text_config_from_json(json));
  });
}

}  // namespace genzi::nn
