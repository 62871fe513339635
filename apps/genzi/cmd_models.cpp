// genzi models check DIR [--json FILE]: what a downloaded model folder is (an SD inpainting pipeline, a CLIP model,
// one UNet / VAE / text encoder) and whether genzi can load it, checked without reading tensor data
// (genzi/nn/model_check.h). Prints the report; exits non-zero, naming the folder, when it finds a problem. DIR may be a
// Hugging Face repo id, checked in its local cache snapshot (genzi/nn/hf_cache.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/nn/hf_cache.h"
#include "genzi/nn/model_check.h"

namespace {

struct CheckArgs {
  std::string dir;
  std::string json_file;  // empty: no JSON report
};

void run_check(const CheckArgs& args) {
  const genzi::nn::ModelLocation model = genzi::nn::locate_model(args.dir, "DIR");
  const genzi::nn::ModelCheckReport report = genzi::nn::check_model_folder(model.path);
  std::fputs(genzi::nn::format_report(report).c_str(), stdout);
  std::fflush(stdout);
  // The JSON report is written for failing folders too: it is the machine-readable list of what is wrong.
  if (!args.json_file.empty()) {
    nlohmann::json json = genzi::nn::report_json(report);
    genzi::nn::record_cache_source(model, json);
    genzi::write_file_atomically(args.json_file, json.dump(2) + "\n");
  }
  if (!report.ok()) {
    throw genzi::Error("the model folder has problems (listed above)",
                       {.file = model.path.string(), .expected = "a model folder genzi can load"});
  }
}

}  // namespace

void add_models_command(CLI::App& app) {
  CLI::App* models = app.add_subcommand("models", "inspect downloaded model folders");
  models->require_subcommand(1);
  auto args = std::make_shared<CheckArgs>();
  CLI::App* check = models->add_subcommand(
      "check", "identify a model folder and check its configs, tensor names, shapes and dtypes (reads no tensor data)");
  check->add_option("dir", args->dir,
                    "a diffusers pipeline folder (model_index.json), one model's folder (config.json), or a Hugging "
                    "Face repo id (org/name[@revision]) in the local cache")
      ->required();
  check->add_option("--json", args->json_file, "also write the report as JSON to this file");
  check->callback([args] { run_check(*args); });
}
