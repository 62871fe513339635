#include "genzi/nn/vitpose_config.h"

#include <algorithm>
#include <string>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::nn {
namespace {

ErrorContext field_context(const JsonConfig& json, const std::string& field, const std::string& value,
                           const std::string& expected) {
  return {.file = json.file().string(), .field = field, .value = value, .expected = expected};
}

void require_positive(const JsonConfig& json, const std::string& field, std::int64_t value) {
  require(value > 0, "config field must be positive", field_context(json, field, std::to_string(value), "> 0"));
}

// image_size and patch_size: [height, width], or one number for both (transformers accepts either).
void read_size_pair(const JsonConfig& json, const std::string& field, std::int64_t& height, std::int64_t& width) {
  if (!json.has(field)) return;
  if (json.json().at(field).is_number_integer()) {
    height = width = json.require<std::int64_t>(field);
  } else {
    const auto pair = json.require<std::vector<int>>(field);
    require(pair.size() == 2, "config field must hold [height, width]",
            field_context(json, field, json.json().at(field).dump(), "two integers"));
    height = pair[0];
    width = pair[1];
  }
  require(height > 0 && width > 0, "config field must be positive",
          field_context(json, field, json.json().at(field).dump(), "positive sizes"));
}

// The patch convolution pads 2 pixels on every side, yet transformers sizes the position embeddings for
// image / patch patches: the two agree only when the padding adds no patch row or column.
void require_patch_grid(const JsonConfig& json, std::int64_t image, std::int64_t patch, const std::string& axis) {
  const std::int64_t convolved = (image + 4 - patch) / patch + 1;
  require(image >= patch && convolved == image / patch,
          "image_size and patch_size give a patch grid the position embeddings do not fit",
          field_context(json, "patch_size", std::to_string(patch) + " (image " + axis + " " + std::to_string(image) + ")",
                        "a patch size whose 2-pixel padding adds no patch: (image + 4) / patch == image / patch"));
}

std::string stage_name(std::int64_t stage) { return stage == 0 ? "stem" : "stage" + std::to_string(stage); }

// The last stage out_features (which the backbone's forward consults) or else out_indices names; the last
// stage when neither is set.
std::int64_t read_output_stage(const JsonConfig& json, std::int64_t layers) {
  const std::int64_t stages = layers + 1;
  std::vector<std::int64_t> from_features, from_indices;
  if (json.has("out_features")) {
    for (const std::string& name : json.require<std::vector<std::string>>("out_features")) {
      std::int64_t stage = -1;
      for (std::int64_t s = 0; s < stages; ++s) {
        if (stage_name(s) == name) stage = s;
      }
      require(stage >= 0, "out_features names a stage the backbone lacks",
              field_context(json, "out_features", name, "stem or stage1 .. stage" + std::to_string(layers)));
      from_features.push_back(stage);
    }
  }
  if (json.has("out_indices")) {
    for (const int index : json.require<std::vector<int>>("out_indices")) {
      require(index >= -stages && index < stages, "out_indices names a stage the backbone lacks",
              field_context(json, "out_indices", std::to_string(index),
                            "an index in [" + std::to_string(-stages) + ", " + std::to_string(layers) + "]"));
      from_indices.push_back(index < 0 ? index + stages : index);
    }
  }
  if (!from_features.empty() && json.has("out_indices")) {
    require(from_features == from_indices, "out_features and out_indices name different stages",
            field_context(json, "out_indices", json.json().at("out_indices").dump(),
                          "the stages of out_features " + json.json().at("out_features").dump()));
  }
  const std::vector<std::int64_t>& named = json.has("out_features") ? from_features : from_indices;
  if (json.has("out_features") || json.has("out_indices")) {
    require(!named.empty(), "the backbone outputs no stage",
            field_context(json, json.has("out_features") ? "out_features" : "out_indices", "[]", "at least one stage"));
    return *std::max_element(named.begin(), named.end());
  }
  return layers;
}

void require_model_type(const JsonConfig& json, const std::string& expected) {
  if (!json.has("model_type")) return;
  const auto type = json.require<std::string>("model_type");
  require(type == expected, "unsupported model type", field_context(json, "model_type", type, expected));
}

// A number of labels as transformers counts it: the size of id2label, else num_labels, else 2.
std::int64_t read_num_labels(const JsonConfig& json) {
  std::int64_t labels = json.get<std::int64_t>("num_labels", 2);
  if (json.has("id2label")) {
    const nlohmann::json& map = json.json().at("id2label");
    require(map.is_object(), "config field is not an object",
            field_context(json, "id2label", map.dump(), "an object of label index -> name"));
    const auto size = static_cast<std::int64_t>(map.size());
    require(!json.has("num_labels") || size == labels, "num_labels and id2label disagree",
            field_context(json, "num_labels", std::to_string(labels), std::to_string(size) + ", the size of id2label"));
    labels = size;
  }
  require_positive(json, json.has("id2label") ? "id2label" : "num_labels", labels);
  return labels;
}

}  // namespace

VitPoseBackboneConfig vitpose_backbone_config_from_json(const JsonConfig& json) {
  require_model_type(json, "vitpose_backbone");
  VitPoseBackboneConfig c;
  read_size_pair(json, "image_size", c.image_height, c.image_width);
  read_size_pair(json, "patch_size", c.patch_height, c.patch_width);
  c.num_channels = json.get<std::int64_t>("num_channels", c.num_channels);
  c.hidden_size = json.get<std::int64_t>("hidden_size", c.hidden_size);
  c.num_hidden_layers = json.get<std::int64_t>("num_hidden_layers", c.num_hidden_layers);
  c.num_attention_heads = json.get<std::int64_t>("num_attention_heads", c.num_attention_heads);
  c.mlp_ratio = json.get<double>("mlp_ratio", c.mlp_ratio);
  c.num_experts = json.get<std::int64_t>("num_experts", c.num_experts);
  c.part_features = json.get<std::int64_t>("part_features", c.part_features);
  c.hidden_act = activation_from_name(json.get<std::string>("hidden_act", "gelu"), json.file().string(), "hidden_act");
  c.layer_norm_eps = json.get<double>("layer_norm_eps", c.layer_norm_eps);
  c.qkv_bias = json.get<bool>("qkv_bias", c.qkv_bias);

  for (const auto& [field, value] : {std::pair{"num_channels", c.num_channels},
                                     {"hidden_size", c.hidden_size},
                                     {"num_hidden_layers", c.num_hidden_layers},
                                     {"num_attention_heads", c.num_attention_heads},
                                     {"num_experts", c.num_experts}}) {
    require_positive(json, field, value);
  }
  require(c.hidden_size % c.num_attention_heads == 0, "hidden_size is not divisible by num_attention_heads",
          field_context(json, "num_attention_heads", std::to_string(c.num_attention_heads),
                        "a divisor of hidden_size " + std::to_string(c.hidden_size)));
  require(c.intermediate_size() > 0, "config field must be positive",
          field_context(json, "mlp_ratio", std::to_string(c.mlp_ratio), "hidden_size * mlp_ratio >= 1"));
  if (c.mixture_of_experts()) {
    require(c.part_features > 0 && c.part_features < c.hidden_size, "part_features does not fit the hidden size",
            field_context(json, "part_features", std::to_string(c.part_features),
                          "in [1, hidden_size " + std::to_string(c.hidden_size) + ")"));
  }
  require(c.layer_norm_eps > 0, "config field must be positive",
          field_context(json, "layer_norm_eps", std::to_string(c.layer_norm_eps), "> 0"));
  require_patch_grid(json, c.image_height, c.patch_height, "height");
  require_patch_grid(json, c.image_width, c.patch_width, "width");
  c.output_stage = read_output_stage(json, c.num_hidden_layers);
  return c;
}

VitPoseConfig vitpose_config_from_json(const JsonConfig& json) {
  require_model_type(json, "vitpose");
  require(!json.get<bool>("use_timm_backbone", false), "timm backbones are not supported",
          field_context(json, "use_timm_backbone", "true", "false"));
  VitPoseConfig c;
  if (json.has("backbone_config")) {
    const nlohmann::json& sub = json.json().at("backbone_config");
    require(sub.is_object(), "config field is not an object",
            field_context(json, "backbone_config", sub.dump(), "an object"));
    try {
      c.backbone = vitpose_backbone_config_from_json(JsonConfig(json.file(), sub));
    } catch (const Error& e) {
      if (e.context().field.empty()) throw;
      throw Error(e.message(), {.file = e.context().file, .field = "backbone_config." + e.context().field,
                                .value = e.context().value, .expected = e.context().expected});
    }
  } else {
    require(!json.has("backbone"), "backbones named by a hub id are not supported",
            field_context(json, "backbone", json.has("backbone") ? json.json().at("backbone").dump() : "",
                          "a backbone_config object"));
    // transformers' VitPoseConfig() default: the default backbone read at its fourth layer.
    c.backbone = vitpose_backbone_config_from_json(JsonConfig(json.file(), {{"out_indices", {4}}}));
  }
  c.num_labels = read_num_labels(json);
  c.use_simple_decoder = json.get<bool>("use_simple_decoder", c.use_simple_decoder);
  c.scale_factor = json.get<double>("scale_factor", c.scale_factor);
  require(c.scale_factor > 0, "config field must be positive",
          field_context(json, "scale_factor", std::to_string(c.scale_factor), "> 0"));
  return c;
}

}  // namespace genzi::nn
