#include "genzi/imagine/diffusion_source.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/progress.h"

namespace genzi::imagine {

namespace {

std::string strip(const std::string& text) {
  const char* space = " \t\r\n\f\v";
  const std::size_t first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? ", " : "") + parts[i];
  return out;
}

}  // namespace

std::string compose_prompt(const std::string& prefix, const std::string& prompt, const std::string& suffix) {
  std::vector<std::string> parts;
  for (const std::string& part : {prefix, prompt, suffix})
    if (!strip(part).empty()) parts.push_back(strip(part));
  return join(parts);
}

std::string compose_negative(const std::string& negative, const std::string& global_negatives) {
  return join({negative, global_negatives});
}

std::string read_negative_prompts(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = strip(text.substr(start, end - start));
    if (!line.empty()) lines.push_back(line);
    start = end + 1;
  }
  return join(lines);
}

std::string clip_prompt(const std::string& prefix, const std::string& prompt) {
  return strip(prefix).empty() ? prompt : prefix + ", " + prompt;
}

DiffusionSourceOptions DiffusionSourceOptions::from_config(const Config& config) {
  DiffusionSourceOptions options;
  options.prompts.prefix = config.text("imagine.diffusion.prompt_prefix");
  options.prompts.suffix = config.text("imagine.diffusion.prompt_suffix");
  options.prompts.negative = config.text("imagine.diffusion.negative_prompt");
  const std::string negatives_file = config.text("imagine.diffusion.negative_prompts_file");
  if (!negatives_file.empty()) options.prompts.global_negatives = read_negative_prompts(negatives_file);
  DiffusionInpaintSettings& s = options.settings;
  s.steps = config.integer("imagine.diffusion.steps");
  s.guidance = config.number("imagine.diffusion.guidance");
  s.dynamic.start = config.integer("imagine.diffusion.dynamic_mask_start");
  s.dynamic.stop = config.integer("imagine.diffusion.dynamic_mask_stop");
  s.dynamic.average_steps = config.integer("imagine.diffusion.attn_average_steps");
  s.dynamic.threshold_start = config.number("imagine.diffusion.attn_thresh_start");
  s.dynamic.threshold_end = config.number("imagine.diffusion.attn_thresh_end");
  s.attention_side = config.integer("imagine.diffusion.attention_side");
  for (double index : config.numbers("imagine.diffusion.token_indices")) {
    require(index == std::floor(index), "token indices are integers",
            {.field = "imagine.diffusion.token_indices", .value = fmt::format("{}", index), .expected = "integers"});
    s.token_indices.push_back(std::int64_t(index));
  }
  options.scheduler = config.text("imagine.diffusion.scheduler");
  return options;
}

DiffusionSource::DiffusionSource(nn::StableDiffusionInpaint& pipeline, DiffusionSourceOptions options,
                                 nlohmann::json model)
    : pipeline_(&pipeline), options_(std::move(options)), inpainter_(pipeline, options_.settings), model_(std::move(model)) {}

nlohmann::json DiffusionSource::describe() const {
  const DiffusionInpaintSettings& s = options_.settings;
  return {{"mode", "diffusion"},
          {"model", model_},
          {"prompt_prefix", options_.prompts.prefix},
          {"prompt_suffix", options_.prompts.suffix},
          {"negative_prompt", compose_negative(options_.prompts.negative, options_.prompts.global_negatives)},
          {"steps", s.steps},
          {"guidance", s.guidance},
          {"scheduler", options_.scheduler},
          {"dynamic_mask",
           {{"start", s.dynamic.start}, {"stop", s.dynamic.stop}, {"average_steps", s.dynamic.average_steps},
            {"threshold_start", s.dynamic.threshold_start}, {"threshold_end", s.dynamic.threshold_end}}},
          {"token_indices", s.token_indices},
          {"seed_note", "one CPU generator per stage and prior, drawn in the reference's order; not bitwise the "
                        "reference's CUDA stream"}};
}

std::vector<Hypothesis> DiffusionSource::imagine(const ImagineRequest& request) {
  require(request.views != nullptr && request.view_images != nullptr &&
              request.view_images->size() == request.views->views.size(),
          "the diffusion source needs the scene render of every view", {.field = "view_images"});
  const bool refine = request.prior_masks != nullptr;
  if (refine) {
    require(request.prior_masks->size() == request.views->views.size(), "one prior mask per view is needed",
            {.field = "prior_masks", .value = std::to_string(request.prior_masks->size()),
             .expected = std::to_string(request.views->views.size())});
  }
  const std::string prompt = compose_prompt(options_.prompts.prefix, request.prompt, options_.prompts.suffix);
  const std::string negative = compose_negative(options_.prompts.negative, options_.prompts.global_negatives);
  nn::SeededNoise noise(request.seed);
  std::vector<Hypothesis> hypotheses(std::size_t(request.count));
  for (int k = 0; k < request.count; ++k) {
    hypotheses[std::size_t(k)].index = k;
    hypotheses[std::size_t(k)].note = fmt::format("stage {} inpainting {}: \"{}\"", request.stage, k, prompt);
  }
  const std::size_t view_count = request.views->views.size();
  for (std::size_t v = 0; v < view_count; ++v) {
    const Image8& image = (*request.view_images)[v];
    for (int k = 0; k < request.count; ++k) {
      Progress progress(fmt::format("stage {} view {}/{} inpainting {}/{}", request.stage, v + 1, view_count, k + 1,
                                    request.count),
                        options_.settings.steps);
      const auto on_step = [&](int done, int) { progress.set(done); };
      InpaintedView view = refine ? inpainter_.masked(image, (*request.prior_masks)[v], prompt, negative, noise, on_step)
                                  : inpainter_.dynamic(image, prompt, negative, noise, on_step);
      progress.finish();
      hypotheses[std::size_t(k)].views.push_back(ViewHypothesis{.view = request.views->views[v].id,
                                                                .image = std::move(view.image),
                                                                .mask = std::move(view.mask),
                                                                .keypoints = std::nullopt,
                                                                .step_masks = std::move(view.step_masks)});
    }
  }
  return hypotheses;
}

}  // namespace genzi::imagine
