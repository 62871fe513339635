#include "genzi/nn/vitpose_backbone.h"

#include <cmath>
#include <utility>

#include "genzi/core/error.h"
#include "genzi/nn/attention.h"

namespace genzi::nn {

at::Tensor VitPoseMlp::operator()(const at::Tensor& x, std::int64_t expert) const {
  const at::Tensor hidden = activate(activation, fc1(x));
  if (experts.empty()) return fc2(hidden);
  // transformers sums every expert's output masked by (index == i): exactly the chosen expert's output.
  return at::cat({fc2(hidden), experts[static_cast<std::size_t>(expert)](hidden)}, -1);
}

at::Tensor VitPoseBackboneLayer::operator()(const at::Tensor& x, std::int64_t expert) const {
  const at::Tensor h = layernorm_before(x);
  const double scale = 1.0 / std::sqrt(static_cast<double>(x.size(-1) / heads));
  const at::Tensor attended =
      attention(split_heads(query(h), heads), split_heads(key(h), heads), split_heads(value(h), heads), {.scale = scale});
  const at::Tensor y = output(merge_heads(attended)) + x;
  return mlp(layernorm_after(y), expert) + y;
}

VitPoseBackbone::VitPoseBackbone(VitPoseBackboneConfig config, at::Tensor patch_weight, at::Tensor patch_bias,
                                 at::Tensor position_embeddings, std::vector<VitPoseBackboneLayer> layers,
                                 LayerNorm layernorm)
    : config_(config),
      patch_weight_(std::move(patch_weight)),
      patch_bias_(std::move(patch_bias)),
      position_embeddings_(std::move(position_embeddings)),
      layers_(std::move(layers)),
      layernorm_(std::move(layernorm)) {}

std::int64_t VitPoseBackbone::expert_for(std::optional<std::int64_t> dataset_index) const {
  if (!config_.mixture_of_experts()) return 0;
  const std::string experts = std::to_string(config_.num_experts);
  // The config does not name the datasets; ViTPose+ checkpoints follow the training order of the paper, in
  // which index 0 is COCO.
  const std::string meaning = "the index of the training dataset whose expert to use, 0 to " +
                              std::to_string(config_.num_experts - 1) +
                              " (ViTPose+ checkpoints: 0 = COCO; see the model card for the others)";
  require(dataset_index.has_value(), "this ViTPose+ model has " + experts + " experts and needs a dataset index",
          {.field = "dataset_index", .value = "none", .expected = meaning});
  require(*dataset_index >= 0 && *dataset_index < config_.num_experts, "dataset index out of range",
          {.field = "dataset_index", .value = std::to_string(*dataset_index), .expected = meaning});
  return *dataset_index;
}

at::Tensor VitPoseBackbone::feature_map(const at::Tensor& pixel_values, std::optional<std::int64_t> dataset_index) const {
  const std::vector<std::int64_t> expected{pixel_values.dim() > 0 ? pixel_values.size(0) : 1, config_.num_channels,
                                           config_.image_height, config_.image_width};
  require(pixel_values.dim() == 4 && pixel_values.sizes().vec() == expected, "ViTPose pixel values have the wrong shape",
          {.field = "pixel_values", .value = shape_list_text(pixel_values.sizes().vec()),
           .expected = shape_list_text(expected)});
  const std::int64_t expert = expert_for(dataset_index);
  const at::Tensor pixels = pixel_values.to(patch_weight_.device(), patch_weight_.scalar_type());
  const at::Tensor patches = at::conv2d(pixels, patch_weight_, patch_bias_, {config_.patch_height, config_.patch_width},
                                        {2, 2})
                                 .flatten(2)
                                 .transpose(1, 2);  // [N, patches, D]
  // transformers' order of the two additions, kept for identical rounding.
  at::Tensor h = patches + position_embeddings_.slice(1, 1) + position_embeddings_.slice(1, 0, 1);
  for (std::int64_t i = 0; i < config_.output_stage; ++i) h = layers_[static_cast<std::size_t>(i)](h, expert);
  const std::int64_t batch = pixel_values.size(0);
  return layernorm_(h).permute({0, 2, 1}).reshape({batch, -1, config_.grid_height(), config_.grid_width()}).contiguous();
}

VitPoseBackbone load_vitpose_backbone(Weights& weights, const std::string& prefix, const VitPoseBackboneConfig& config) {
  const std::int64_t d = config.hidden_size, inner = config.intermediate_size();
  at::Tensor patch_weight = weights.take(prefix + "embeddings.patch_embeddings.projection.weight",
                                         {d, config.num_channels, config.patch_height, config.patch_width});
  at::Tensor patch_bias = weights.take(prefix + "embeddings.patch_embeddings.projection.bias", {d});
  at::Tensor position_embeddings = weights.take(prefix + "embeddings.position_embeddings", {1, config.num_patches() + 1, d});
  std::vector<VitPoseBackboneLayer> layers;
  for (std::int64_t i = 0; i < config.num_hidden_layers; ++i) {
    const std::string p = prefix + "encoder.layer." + std::to_string(i) + ".";
    VitPoseMlp mlp{.fc1 = load_linear(weights, p + "mlp.fc1", d, inner),
                   .fc2 = load_linear(weights, p + "mlp.fc2", inner,
                                      config.mixture_of_experts() ? d - config.part_features : d),
                   .experts = {},
                   .activation = config.hidden_act};
    if (config.mixture_of_experts()) {
      for (std::int64_t e = 0; e < config.num_experts; ++e) {
        mlp.experts.push_back(load_linear(weights, p + "mlp.experts." + std::to_string(e), inner, config.part_features));
      }
    }
    layers.push_back({.layernorm_before = load_layer_norm(weights, p + "layernorm_before", d, config.layer_norm_eps),
                      .layernorm_after = load_layer_norm(weights, p + "layernorm_after", d, config.layer_norm_eps),
                      .query = load_linear(weights, p + "attention.attention.query", d, d, config.qkv_bias),
                      .key = load_linear(weights, p + "attention.attention.key", d, d, config.qkv_bias),
                      .value = load_linear(weights, p + "attention.attention.value", d, d, config.qkv_bias),
                      .output = load_linear(weights, p + "attention.output.dense", d, d),
                      .mlp = std::move(mlp),
                      .heads = config.num_attention_heads});
  }
  LayerNorm layernorm = load_layer_norm(weights, prefix + "layernorm", d, config.layer_norm_eps);
  return VitPoseBackbone(config, std::move(patch_weight), std::move(patch_bias), std::move(position_embeddings),
                         std::move(layers), std::move(layernorm));
}

}  // namespace genzi::nn
