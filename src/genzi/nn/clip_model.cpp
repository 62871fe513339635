#include "genzi/nn/clip_model.h"

#include <utility>

#include "genzi/core/error.h"
#include "genzi/nn/model_folder.h"

namespace genzi::nn {
namespace {

// The sub-config transformers' CLIPConfig builds: *_config_dict wins over *_config; absent means defaults.
JsonConfig sub_config(const JsonConfig& json, const std::string& name) {
  for (const std::string& field : {name + "_dict", name}) {
    if (!json.has(field)) continue;
    require(json.json().at(field).is_object(), "config field is not an object",
            {.file = json.file().string(), .field = field, .expected = "an object"});
    return JsonConfig(json.file(), json.json().at(field));
  }
  return JsonConfig(json.file(), nlohmann::json::object());
}

template <typename Parse>
auto parse_sub_config(const JsonConfig& json, const std::string& name, Parse parse) {
  const std::string field = json.has(name + "_dict") ? name + "_dict" : name;
  try {
    return parse(sub_config(json, name));
  } catch (const Error& e) {
    if (e.context().field.empty()) throw;
    throw Error(e.message(), {.file = e.context().file, .field = field + "." + e.context().field,
                              .value = e.context().value, .expected = e.context().expected});
  }
}

at::Tensor normalised(const at::Tensor& features) { return features / features.norm(2, -1, true); }

}  // namespace

ClipConfig clip_config_from_json(const JsonConfig& json) {
  ClipConfig c;
  c.text = parse_sub_config(json, "text_config", clip_text_config_from_json);
  c.vision = parse_sub_config(json, "vision_config", clip_vision_config_from_json);
  c.projection_dim = json.get<std::int64_t>("projection_dim", c.projection_dim);
  c.logit_scale_init_value = json.get<double>("logit_scale_init_value", c.logit_scale_init_value);
  require(c.projection_dim > 0, "config field must be positive",
          {.file = json.file().string(), .field = "projection_dim", .value = std::to_string(c.projection_dim),
           .expected = "> 0"});
  return c;
}

ClipModel::ClipModel(ClipConfig config, ClipTextModel text_model, ClipVisionModel vision_model, Linear text_projection,
                     Linear visual_projection, at::Tensor logit_scale)
    : config_(std::move(config)),
      text_model_(std::move(text_model)),
      vision_model_(std::move(vision_model)),
      text_projection_(std::move(text_projection)),
      visual_projection_(std::move(visual_projection)),
      logit_scale_(std::move(logit_scale)) {}

at::Tensor ClipModel::text_features(const at::Tensor& input_ids) const {
  return text_projection_(text_model_.forward(input_ids).pooler_output);
}

at::Tensor ClipModel::image_features(const at::Tensor& pixel_values) const {
  return visual_projection_(vision_model_.forward(pixel_values).pooler_output);
}

at::Tensor ClipModel::text_embeds(const at::Tensor& input_ids) const { return normalised(text_features(input_ids)); }

at::Tensor ClipModel::image_embeds(const at::Tensor& pixel_values) const {
  return normalised(image_features(pixel_values));
}

ClipLogits ClipModel::logits(const at::Tensor& pixel_values, const at::Tensor& input_ids) const {
  const at::Tensor logits_per_text = at::matmul(text_embeds(input_ids), image_embeds(pixel_values).t()) * logit_scale_.exp();
  return {.logits_per_image = logits_per_text.t(), .logits_per_text = logits_per_text};
}

ClipModel load_clip_model_weights(Weights& weights, const ClipConfig& config) {
  ClipTextModel text = load_clip_text_transformer(weights, "text_model.", config.text);
  ClipVisionModel vision = load_clip_vision_transformer(weights, "vision_model.", config.vision);
  Linear text_projection =
      load_linear(weights, "text_projection", config.text.hidden_size, config.projection_dim, /*bias=*/false);
  Linear visual_projection =
      load_linear(weights, "visual_projection", config.vision.hidden_size, config.projection_dim, /*bias=*/false);
  at::Tensor logit_scale = weights.take("logit_scale", {});
  return ClipModel(config, std::move(text), std::move(vision), std::move(text_projection), std::move(visual_projection),
                   std::move(logit_scale));
}

ClipModel load_clip_model(const std::filesystem::path& dir, at::ScalarType dtype, at::Device device) {
  return load_model_folder(dir, "clip", dtype, device, [](const JsonConfig& json, Weights& weights) {
    return load_clip_model_weights(weights, clip_config_from_json(json));
  });
}

at::Tensor clip_cosine(const at::Tensor& image_embeds, const at::Tensor& text_embeds) {
  return at::matmul(image_embeds.to(at::kFloat), text_embeds.to(at::kFloat).t());
}

at::Tensor clip_view_cosines(const ClipModel& model, const ClipImageProcessorConfig& processor,
                             const std::vector<Image8>& views, const at::Tensor& input_ids) {
  require(input_ids.dim() == 2 && input_ids.size(0) == 1, "a CLIP score takes one prompt",
          {.field = "input_ids", .value = shape_list_text(input_ids.sizes().vec()), .expected = "[1, tokens]"});
  const at::Tensor pixels = clip_pixel_values(views, processor).to(model.device(), model.dtype());
  return clip_cosine(model.image_embeds(pixels), model.text_embeds(input_ids.to(model.device()))).select(1, 0);
}

double clip_score(const ClipModel& model, const ClipImageProcessorConfig& processor, const std::vector<Image8>& views,
                  const at::Tensor& input_ids) {
  return clip_view_cosines(model, processor, views, input_ids).mean().item<double>();
}

}  // namespace genzi::nn
