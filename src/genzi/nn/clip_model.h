#pragma once
// transformers 4.31 CLIPModel (openai/clip-vit-base-patch32 for genzi's CLIP score): the text and vision towers,
// bias-free text_projection / visual_projection, L2-normalised embeddings and logit_scale. The CLIP score of the
// reference (spec §8.1) is the plain cosine of the normalised embeddings, without the logit scale, averaged over
// the views of a result.
#include <ATen/ATen.h>

#include <filesystem>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/nn/clip_image_processor.h"
#include "genzi/nn/clip_text_model.h"
#include "genzi/nn/clip_vision_model.h"

namespace genzi::nn {

struct ClipConfig {
  ClipTextConfig text;
  ClipVisionConfig vision;
  std::int64_t projection_dim = 512;
  double logit_scale_init_value = 2.6592;  // the untrained value; checkpoints store logit_scale (ln 100)
};

// A CLIPModel config.json: text_config / vision_config sub-objects (absent: all defaults). As in transformers,
// a text_config_dict / vision_config_dict (older exports) replaces the corresponding *_config. Errors name the
// file and the field as "text_config.<field>".
ClipConfig clip_config_from_json(const JsonConfig& json);

struct ClipLogits {
  at::Tensor logits_per_image;  // [images, texts] = exp(logit_scale) · cos
  at::Tensor logits_per_text;   // its transpose
};

class ClipModel {
 public:
  ClipModel(ClipConfig config, ClipTextModel text_model, ClipVisionModel vision_model, Linear text_projection,
            Linear visual_projection, at::Tensor logit_scale);

  const ClipConfig& config() const { return config_; }
  const ClipTextModel& text_model() const { return text_model_; }
  const ClipVisionModel& vision_model() const { return vision_model_; }
  const at::Tensor& logit_scale() const { return logit_scale_; }  // 0-d, before exp

  // get_text_features / get_image_features: the projected pooled outputs, [B, projection_dim], not normalised.
  at::Tensor text_features(const at::Tensor& input_ids) const;
  at::Tensor image_features(const at::Tensor& pixel_values) const;
  // The same divided by their L2 norms (CLIPModel.forward's text_embeds / image_embeds).
  at::Tensor text_embeds(const at::Tensor& input_ids) const;
  at::Tensor image_embeds(const at::Tensor& pixel_values) const;
  ClipLogits logits(const at::Tensor& pixel_values, const at::Tensor& input_ids) const;

  at::Device device() const { return logit_scale_.device(); }
  at::ScalarType dtype() const { return logit_scale_.scalar_type(); }

 private:
  ClipConfig config_;
  ClipTextModel text_model_;
  ClipVisionModel vision_model_;
  Linear text_projection_;
  Linear visual_projection_;
  at::Tensor logit_scale_;
};

ClipModel load_clip_model_weights(Weights& weights, const ClipConfig& config);
// A transformers CLIPModel folder (config.json + model.safetensors or its fp16 variant), strictly loaded.
ClipModel load_clip_model(const std::filesystem::path& dir, at::ScalarType dtype, at::Device device = at::kCPU);

// Cosine similarity of normalised embeddings: [images, P] · [texts, P]ᵀ -> [images, texts], float32.
at::Tensor clip_cosine(const at::Tensor& image_embeds, const at::Tensor& text_embeds);

// Spec §8.1: cos(image_embeds(view), text_embeds(input_ids)) per view, [views] float32, input_ids [1, N] the
// prompt's ids (BOS .. EOS, unpadded). The views are preprocessed with `processor` and run in one batch.
at::Tensor clip_view_cosines(const ClipModel& model, const ClipImageProcessorConfig& processor,
                             const std::vector<Image8>& views, const at::Tensor& input_ids);
// Their mean: the CLIP score of one result.
double clip_score(const ClipModel& model, const ClipImageProcessorConfig& processor, const std::vector<Image8>& views,
                  const at::Tensor& input_ids);

}  // namespace genzi::nn
