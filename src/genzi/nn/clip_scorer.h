#pragma once
// The CLIP score of the reference (spec §8.1) from one downloaded folder: a transformers CLIPModel folder as
// openai/clip-vit-base-patch32 ships it, with its tokenizer (vocab.json, merges.txt) and preprocessor_config.json
// beside the weights. The prompt is tokenised unpadded and truncated to the tokenizer's model_max_length, as
// `tokenizer([prompt], padding=True, truncation=True)` does for a single prompt.
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/core/image.h"
#include "genzi/nn/clip_image_processor.h"
#include "genzi/nn/clip_model.h"
#include "genzi/nn/clip_tokenizer.h"

namespace genzi::nn {

class ClipScorer {
 public:
  // Throws genzi::Error naming the folder and the missing file (e.g. a model folder without its tokenizer).
  static ClipScorer load(const std::filesystem::path& dir, at::ScalarType dtype = at::kFloat,
                         at::Device device = at::kCPU);

  // BOS + content + EOS, the content cut so that the whole fits model_max_length: [1, N] int64.
  at::Tensor prompt_ids(const std::string& prompt) const;
  // The cosine of each view with the prompt, in view order.
  std::vector<double> view_cosines(const std::vector<Image8>& views, const std::string& prompt) const;
  // Their mean.
  double score(const std::vector<Image8>& views, const std::string& prompt) const;

  const ClipModel& model() const { return model_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  ClipScorer(std::filesystem::path dir, ClipModel model, ClipTokenizer tokenizer, ClipImageProcessorConfig processor)
      : dir_(std::move(dir)), model_(std::move(model)), tokenizer_(std::move(tokenizer)), processor_(processor) {}

  std::filesystem::path dir_;
  ClipModel model_;
  ClipTokenizer tokenizer_;
  ClipImageProcessorConfig processor_;
};

}  // namespace genzi::nn
