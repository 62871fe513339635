#pragma once
// Real mode's HypothesisSource: every view inpainted by Stable Diffusion the reference's way (spec §1.2, §4).
// Stage 0 uses dynamic masks; stage 1 paints inside the prior's dilated silhouettes (request.prior_masks). The
// source makes images and masks only: the 2D pose estimator looks at them afterwards (ViewHypothesis::keypoints
// stays empty).
//
// Draw order (§4.7): one generator per call (that is, per prompt, stage and prior), seeded with request.seed;
// views in ViewSet order and, for each view, its `count` inpaintings consecutively. Hypothesis k gathers the
// k-th inpainting of every view.
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "genzi/core/config.h"
#include "genzi/imagine/diffusion_inpainter.h"
#include "genzi/imagine/hypothesis.h"
#include "genzi/nn/sd_inpaint_pipeline.h"

namespace genzi::imagine {

struct DiffusionPrompts {
  std::string prefix;             // prompt_prefix, e.g. "a woman"
  std::string suffix;             // prompt_suffix
  std::string negative;           // the per-prompt negative
  std::string global_negatives;   // the negatives file's lines, joined
};

// §1.2: ", ".join of the non-empty stripped parts of [prefix, prompt, suffix].
std::string compose_prompt(const std::string& prefix, const std::string& prompt, const std::string& suffix);
// §1.2: ", ".join([negative, global_negatives]), as the reference joins them (an empty part still adds ", ").
std::string compose_negative(const std::string& negative, const std::string& global_negatives);
// §1.1: one negative prompt per non-empty line, stripped, joined with ", ". Throws genzi::Error naming the file.
std::string read_negative_prompts(const std::filesystem::path& path);
// §8.1: the CLIP ranking's prompt, prefix + ", " + prompt without the suffix (just the prompt without a prefix).
std::string clip_prompt(const std::string& prefix, const std::string& prompt);

struct DiffusionSourceOptions {
  DiffusionPrompts prompts;
  DiffusionInpaintSettings settings;
  std::string scheduler = "dpm_solver_multistep";

  // imagine.diffusion.* of the config (negative_prompts_file is read here).
  static DiffusionSourceOptions from_config(const Config& config);
};

class DiffusionSource final : public HypothesisSource {
 public:
  // `pipeline` must outlive the source; `model` is what run records show for it (genzi::cli::model_record).
  DiffusionSource(nn::StableDiffusionInpaint& pipeline, DiffusionSourceOptions options, nlohmann::json model);

  std::string mode() const override { return "diffusion"; }
  std::string keypoint_layout() const override { return ""; }  // none: a pose estimator reads the images
  // {"mode": "diffusion", "model": ..., "prompt_prefix", "prompt_suffix", "negative_prompt", "steps", "guidance",
  //  "scheduler", "dynamic_mask": {...}, "token_indices"}
  nlohmann::json describe() const override;
  std::vector<Hypothesis> imagine(const ImagineRequest& request) override;

  const DiffusionSourceOptions& options() const { return options_; }

 private:
  nn::StableDiffusionInpaint* pipeline_;
  DiffusionSourceOptions options_;
  DiffusionInpainter inpainter_;
  nlohmann::json model_;
};

}  // namespace genzi::imagine
