#include "genzi/nn/clip_scorer.h"

#include <torch/types.h>

#include <numeric>

#include "genzi/core/error.h"

namespace genzi::nn {

namespace fs = std::filesystem;

ClipScorer ClipScorer::load(const fs::path& dir, at::ScalarType dtype, at::Device device) {
  for (const char* file : {"vocab.json", "merges.txt"}) {
    require(fs::exists(dir / file), "the CLIP folder has no tokenizer (the CLIP score needs the prompt's tokens)",
            {.file = (dir / file).string(), .expected = "the tokenizer files of the CLIP model beside its config.json"});
  }
  return ClipScorer(dir, load_clip_model(dir, dtype, device), ClipTokenizer::load(dir),
                    read_clip_image_processor_config(dir));
}

at::Tensor ClipScorer::prompt_ids(const std::string& prompt) const {
  std::vector<std::int64_t> content = tokenizer_.encode(prompt);
  const std::size_t room = tokenizer_.model_max_length() - 2;
  if (content.size() > room) content.resize(room);
  std::vector<std::int64_t> ids{tokenizer_.bos_id()};
  ids.insert(ids.end(), content.begin(), content.end());
  ids.push_back(tokenizer_.eos_id());
  return torch::tensor(ids, torch::kLong).unsqueeze(0);
}

std::vector<double> ClipScorer::view_cosines(const std::vector<Image8>& views, const std::string& prompt) const {
  require(!views.empty(), "a CLIP score needs at least one image", {.field = "views"});
  const at::Tensor cosines = clip_view_cosines(model_, processor_, views, prompt_ids(prompt)).to(at::kCPU, at::kDouble).contiguous();
  return {cosines.data_ptr<double>(), cosines.data_ptr<double>() + cosines.numel()};
}

double ClipScorer::score(const std::vector<Image8>& views, const std::string& prompt) const {
  const std::vector<double> cosines = view_cosines(views, prompt);
  return std::accumulate(cosines.begin(), cosines.end(), 0.0) / double(cosines.size());
}

}  // namespace genzi::nn
