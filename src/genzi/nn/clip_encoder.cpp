#include "genzi/nn/clip_encoder.h"

#include <cmath>

#include "genzi/nn/attention.h"

namespace genzi::nn {

at::Tensor ClipEncoderLayer::operator()(const at::Tensor& x, bool causal) const {
  const at::Tensor h = layer_norm1(x);
  // transformers scales the query projection before q·kᵀ; doing the same keeps the rounding identical.
  const double scale = std::pow(static_cast<double>(x.size(-1) / heads), -0.5);
  const at::Tensor q = split_heads(q_proj(h) * scale, heads);
  const at::Tensor k = split_heads(k_proj(h), heads);
  const at::Tensor v = split_heads(v_proj(h), heads);
  const at::Tensor attended = attention(q, k, v, {.scale = 1.0, .causal = causal});
  const at::Tensor y = x + out_proj(merge_heads(attended));
  return y + fc2(activate(activation, fc1(layer_norm2(y))));
}

at::Tensor ClipEncoder::operator()(const at::Tensor& x, bool causal) const {
  at::Tensor h = x;
  for (const ClipEncoderLayer& layer : layers) h = layer(h, causal);
  return h;
}

void read_clip_encoder_shape(const JsonConfig& json, ClipEncoderShape& shape) {
  shape.hidden_size = json.get<std::int64_t>("hidden_size", shape.hidden_size);
  shape.intermediate_size = json.get<std::int64_t>("intermediate_size", shape.intermediate_size);
  shape.num_hidden_layers = json.get<std::int64_t>("num_hidden_layers", shape.num_hidden_layers);
  shape.num_attention_heads = json.get<std::int64_t>("num_attention_heads", shape.num_attention_heads);
  shape.hidden_act = activation_from_name(json.get<std::string>("hidden_act", "quick_gelu"), json.file().string(), "hidden_act");
  shape.layer_norm_eps = json.get<double>("layer_norm_eps", shape.layer_norm_eps);
  for (const auto& [field, value] : {std::pair{"hidden_size", shape.hidden_size},
                                     {"intermediate_size", shape.intermediate_size},
                                     {"num_hidden_layers", shape.num_hidden_layers},
                                     {"num_attention_heads", shape.num_attention_heads}}) {
    require_positive_field(json, field, value);
  }
  require(shape.hidden_size % shape.num_attention_heads == 0, "hidden_size is not divisible by num_attention_heads",
          {.file = json.file().string(), .field = "num_attention_heads", .value = std::to_string(shape.num_attention_heads),
           .expected = "a divisor of hidden_size " + std::to_string(shape.hidden_size)});
}

void require_positive_field(const JsonConfig& json, const std::string& field, std::int64_t value) {
  require(value > 0, "config field must be positive",
          {.file = json.file().string(), .field = field, .value = std::to_string(value), .expected = "> 0"});
}

ClipEncoder load_clip_encoder(Weights& weights, const std::string& prefix, const ClipEncoderShape& shape) {
  const std::int64_t d = shape.hidden_size, inner = shape.intermediate_size;
  ClipEncoder encoder;
  for (std::int64_t i = 0; i < shape.num_hidden_layers; ++i) {
    const std::string p = prefix + ".layers." + std::to_string(i);
    encoder.layers.push_back({.q_proj = load_linear(weights, p + ".self_attn.q_proj", d, d),
                              .k_proj = load_linear(weights, p + ".self_attn.k_proj", d, d),
                              .v_proj = load_linear(weights, p + ".self_attn.v_proj", d, d),
                              .out_proj = load_linear(weights, p + ".self_attn.out_proj", d, d),
                              .layer_norm1 = load_layer_norm(weights, p + ".layer_norm1", d, shape.layer_norm_eps),
                              .layer_norm2 = load_layer_norm(weights, p + ".layer_norm2", d, shape.layer_norm_eps),
                              .fc1 = load_linear(weights, p + ".mlp.fc1", d, inner),
                              .fc2 = load_linear(weights, p + ".mlp.fc2", inner, d),
                              .heads = shape.num_attention_heads,
                              .activation = shape.hidden_act});
  }
  return encoder;
}

}  // namespace genzi::nn
