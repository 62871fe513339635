// genzi inpaint: one image through Stable Diffusion inpainting the reference's way (spec §4), either with
// dynamic masks from the human tokens' cross-attention (stage 0) or inside a given mask, optionally dilated as
// the refinement stage dilates silhouettes (stage 1).
//
// OUT/inpaint_{k:03d}.png           the k-th inpainting (k = 0..count-1, consecutive draws of one seeded generator)
// OUT/inpaint_{k:03d}_mask.png      the mask of its last step (0/255)
// OUT/inpaint_{k:03d}/mask_{i:03d}.png  the latent-resolution mask of steps 0, 5, … (the reference's debug masks)
// OUT/inpaint.json                  what ran; written last, so its presence means every image above is whole
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/image.h"
#include "genzi/core/log.h"
#include "genzi/core/progress.h"
#include "genzi/imagine/diffusion_inpainter.h"
#include "genzi/imagine/inpaint_masks.h"
#include "genzi/nn/hf_cache.h"
#include "nn_flags.h"

namespace {

namespace fs = std::filesystem;

struct InpaintArgs {
  std::string sd_dir;
  std::string image_file;
  std::string mask_file;
  bool dynamic = false;
  int dilate_size = 0;
  int dilate_iterations = 0;
  std::string prompt;
  std::string negative;
  std::string out_dir;
  int count = 1;
  std::uint64_t seed = 1;
  genzi::imagine::DiffusionInpaintSettings settings;
  std::string scheduler = "dpm_solver_multistep";
  genzi::cli::ModelFlags model;
};

void run_inpaint(const InpaintArgs& args) {
  using namespace genzi;
  require(args.dynamic != !args.mask_file.empty(), "give exactly one of --dynamic and --mask",
          {.field = "--mask", .expected = "--mask FILE (a fixed mask) or --dynamic (masks from the prompt)"});
  require(args.count >= 1, "the inpainting count must be positive",
          {.field = "--count", .value = std::to_string(args.count), .expected = ">= 1"});
  const nn::ModelLocation sd = nn::locate_model(args.sd_dir, "--sd");  // before the images: a wrong id costs nothing
  const Image8 image = read_image(args.image_file);
  Image8 mask;
  if (!args.dynamic) {
    mask = read_image(args.mask_file);
    require(mask.width == image.width && mask.height == image.height, "the mask and the image differ in size",
            {.file = args.mask_file, .value = fmt::format("{}x{}", mask.width, mask.height),
             .expected = fmt::format("{}x{} like {}", image.width, image.height, args.image_file)});
    if (mask.channels != 1) {  // the first channel, as the reference reads 3-channel mask PNGs
      Image8 first(mask.width, mask.height, 1);
      for (int y = 0; y < mask.height; ++y)
        for (int x = 0; x < mask.width; ++x) first.at(x, y) = mask.at(x, y, 0);
      mask = std::move(first);
    }
    // Without --dilate the mask is used as given (the pipeline repaints >= 128); dilation also binarises (> 0),
    // as the refinement stage treats its silhouettes.
    if (args.dilate_size > 0 && args.dilate_iterations > 0)
      mask = imagine::dilate_silhouette(mask, args.dilate_size, args.dilate_iterations);
  }

  const auto start = std::chrono::steady_clock::now();
  nn::InpaintOptions options = cli::inpaint_options(args.model);
  options.scheduler = args.scheduler;
  log::info(fmt::format("loading {} ({}, {})", sd.path.string(), args.model.dtype, args.model.device));
  nn::StableDiffusionInpaint pipeline = nn::StableDiffusionInpaint::load(sd.path, options);
  const imagine::DiffusionInpainter inpainter(pipeline, args.settings);
  std::vector<std::int64_t> tokens;
  if (args.dynamic) tokens = inpainter.token_positions(args.prompt);  // a prompt without a person fails here, early

  const fs::path out(args.out_dir);
  fs::remove(out / "inpaint.json");  // the completion record of an earlier run must not vouch for this one's images
  nn::SeededNoise noise(args.seed);
  nlohmann::json runs = nlohmann::json::array();
  for (int k = 0; k < args.count; ++k) {
    Progress progress(fmt::format("inpainting {} of {}", k + 1, args.count), args.settings.steps);
    const auto on_step = [&](int done, int) { progress.set(done); };
    const imagine::InpaintedView view =
        args.dynamic ? inpainter.dynamic(image, args.prompt, args.negative, noise, on_step)
                     : inpainter.masked(image, mask, args.prompt, args.negative, noise, on_step);
    progress.finish();
    const std::string name = fmt::format("inpaint_{:03d}", k);
    write_image(out / (name + ".png"), view.image);
    write_image(out / (name + "_mask.png"), view.mask);
    for (const auto& [step, step_mask] : view.step_masks)
      write_image(out / name / fmt::format("mask_{:03d}.png", step), step_mask);
    runs.push_back({{"image", name + ".png"}, {"mask", name + "_mask.png"}});
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json record = {
      {"mode", args.dynamic ? "dynamic" : "mask"},
      {"model", cli::model_record(sd, args.model)},
      {"scheduler", args.scheduler},
      {"image", args.image_file},
      {"mask", args.dynamic ? nlohmann::json(nullptr) : nlohmann::json(args.mask_file)},
      {"dilate", {{"size", args.dilate_size}, {"iterations", args.dilate_iterations}}},
      {"prompt", args.prompt},
      {"negative_prompt", args.negative},
      {"token_positions", tokens},
      {"steps", args.settings.steps},
      {"guidance", args.settings.guidance},
      {"dynamic_mask",
       {{"start", args.settings.dynamic.start}, {"stop", args.settings.dynamic.stop},
        {"quantile_start", args.settings.dynamic.threshold_start}, {"quantile_end", args.settings.dynamic.threshold_end},
        {"average_steps", args.settings.dynamic.average_steps}}},
      {"seed", args.seed},
      {"seed_note", "draws of one CPU generator in the reference's order; not bitwise the reference's CUDA stream"},
      {"inpaintings", runs},
      {"seconds", seconds}};
  write_file_atomically(out / "inpaint.json", record.dump(2) + "\n");
  std::printf("%d inpainting(s) in %s (%.1f s)\n", args.count, args.out_dir.c_str(), seconds);
}

}  // namespace

void add_inpaint_command(CLI::App& app) {
  auto args = std::make_shared<InpaintArgs>();
  CLI::App* cmd = app.add_subcommand("inpaint", "Stable Diffusion inpainting of one image (dynamic or fixed mask)");
  cmd->add_option("--sd", args->sd_dir,
                  "a diffusers StableDiffusionInpaintPipeline folder (SD2- or SD1.5-inpainting), or a Hugging Face "
                  "repo id (org/name[@revision]) in the local cache")
      ->required();
  cmd->add_option("--image", args->image_file, "the image (PNG/JPEG; sides multiples of 8)")->required();
  cmd->add_option("--mask", args->mask_file, "a fixed mask: white is repainted");
  cmd->add_flag("--dynamic", args->dynamic, "masks from the human tokens' cross-attention (stage 0)");
  cmd->add_option("--dilate", args->dilate_size, "dilate --mask with a SIZE x SIZE ones kernel (refinement uses 11)");
  cmd->add_option("--dilate-iterations", args->dilate_iterations, "dilation iterations (refinement uses 8)");
  cmd->add_option("--prompt", args->prompt, "the prompt, e.g. \"a woman, sitting on a bench\"")->required();
  cmd->add_option("--negative", args->negative, "the negative prompt");
  cmd->add_option("--out", args->out_dir, "output folder")->required();
  cmd->add_option("--count", args->count, "inpaintings to make (consecutive draws of one generator)");
  cmd->add_option("--seed", args->seed, "generator seed (the reference uses 1)");
  cmd->add_option("--steps", args->settings.steps, "denoising steps");
  cmd->add_option("--guidance", args->settings.guidance, "classifier-free guidance scale");
  cmd->add_option("--token-index", args->settings.token_indices,
                  "token positions of the person in the prompt (negative: from the end); default: found from the words");
  cmd->add_option("--mask-start", args->settings.dynamic.start, "first step whose attention updates the mask");
  cmd->add_option("--mask-stop", args->settings.dynamic.stop, "the mask is frozen after this step");
  cmd->add_option("--mask-quantile", args->settings.dynamic.threshold_start,
                  "attention quantile above which pixels are repainted (every updating step)");
  cmd->add_option("--attention-side", args->settings.attention_side,
                  "side of the attention layers the mask reads (0: image side / 32, i.e. 16 at 512)");
  cmd->add_option("--scheduler", args->scheduler, "dpm_solver_multistep | ddim")
      ->check(CLI::IsMember({"dpm_solver_multistep", "ddim"}));
  genzi::cli::add_model_flags(*cmd, args->model);
  cmd->callback([args] {
    // One quantile for every step, as the reference's configs have it (start = end).
    args->settings.dynamic.threshold_end = args->settings.dynamic.threshold_start;
    run_inpaint(*args);
  });
}
