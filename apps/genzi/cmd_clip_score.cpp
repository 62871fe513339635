// genzi clip-score: the reference's CLIP score (spec §8.1) of one or more images against a prompt: the cosine of
// each image's CLIP embedding with the prompt's, and their mean (the score of a result whose views they are).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/image.h"
#include "genzi/nn/clip_scorer.h"
#include "genzi/nn/hf_cache.h"
#include "nn_flags.h"

namespace {

struct ClipScoreArgs {
  std::string clip_dir;
  std::vector<std::string> images;
  std::string text;
  std::string json_file;
  genzi::cli::ModelFlags model;
};

void run_clip_score(const ClipScoreArgs& args) {
  using namespace genzi;
  const nn::ModelLocation clip = nn::locate_model(args.clip_dir, "--clip");
  std::vector<Image8> views;
  for (const std::string& file : args.images) views.push_back(read_image(file));
  const nn::ClipScorer scorer =
      nn::ClipScorer::load(clip.path, cli::model_dtype(args.model), cli::model_device(args.model));
  const std::vector<double> cosines = scorer.view_cosines(views, args.text);
  double mean = 0;
  for (double c : cosines) mean += c / double(cosines.size());
  nlohmann::json per_image = nlohmann::json::array();
  for (std::size_t i = 0; i < cosines.size(); ++i) {
    std::printf("%.6f  %s\n", cosines[i], args.images[i].c_str());
    per_image.push_back({{"image", args.images[i]}, {"cosine", cosines[i]}});
  }
  std::printf("%.6f  mean over %zu image(s): \"%s\"\n", mean, cosines.size(), args.text.c_str());
  if (!args.json_file.empty()) {
    const nlohmann::json record = {{"model", cli::model_record(clip, args.model)},
                                   {"text", args.text},
                                   {"images", per_image},
                                   {"score", mean}};
    write_file_atomically(args.json_file, record.dump(2) + "\n");
  }
}

}  // namespace

void add_clip_score_command(CLI::App& app) {
  auto args = std::make_shared<ClipScoreArgs>();
  CLI::App* cmd = app.add_subcommand("clip-score", "CLIP score of images against a prompt (the reference's ranking score)");
  cmd->add_option("--clip", args->clip_dir,
                  "a transformers CLIPModel folder with its tokenizer, or a Hugging Face repo id in the local cache "
                  "(openai/clip-vit-base-patch32[@revision])")
      ->required();
  cmd->add_option("--image", args->images, "an image (repeat for several views)")->required();
  cmd->add_option("--text", args->text, "the prompt, e.g. \"a woman, sitting on a bench\"")->required();
  cmd->add_option("--json", args->json_file, "also write the scores as JSON to this file");
  genzi::cli::add_model_flags(*cmd, args->model);
  cmd->callback([args] { run_clip_score(*args); });
}
