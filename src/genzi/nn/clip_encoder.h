#pragma once
// The transformer encoder CLIP's text and vision towers share (transformers 4.31 CLIPEncoder / CLIPEncoderLayer):
// pre-LN layers, x += out_proj(attention(layer_norm1(x))), then x += fc2(act(fc1(layer_norm2(x)))).
#include <ATen/ATen.h>

#include <cstdint>
#include <string>
#include <vector>

#include "genzi/nn/json_config.h"
#include "genzi/nn/layers.h"

namespace genzi::nn {

// The config fields of the encoder; the text and vision configs extend it with their own defaults.
struct ClipEncoderShape {
  std::int64_t hidden_size = 0;
  std::int64_t intermediate_size = 0;
  std::int64_t num_attention_heads = 0;
  std::int64_t num_hidden_layers = 0;
  Activation hidden_act = Activation::quick_gelu;
  double layer_norm_eps = 1e-5;
};

// Reads the encoder's fields present in `json` over the values `shape` holds, and checks them (positive sizes,
// heads dividing the width). Errors name json.file() and the field.
void read_clip_encoder_shape(const JsonConfig& json, ClipEncoderShape& shape);
// Throws genzi::Error naming json.file() and `field` unless value > 0.
void require_positive_field(const JsonConfig& json, const std::string& field, std::int64_t value);

struct ClipEncoderLayer {
  Linear q_proj, k_proj, v_proj, out_proj;
  LayerNorm layer_norm1, layer_norm2;
  Linear fc1, fc2;
  std::int64_t heads = 1;
  Activation activation = Activation::quick_gelu;
  // x: [B, N, D]. `causal`: token i attends to tokens 0..i only (the text tower).
  at::Tensor operator()(const at::Tensor& x, bool causal) const;
};

struct ClipEncoder {
  std::vector<ClipEncoderLayer> layers;
  at::Tensor operator()(const at::Tensor& x, bool causal) const;
};

// Layers `prefix`.layers.{i}.* (prefix e.g. "text_model.encoder").
ClipEncoder load_clip_encoder(Weights& weights, const std::string& prefix, const ClipEncoderShape& shape);

}  // namespace genzi::nn
