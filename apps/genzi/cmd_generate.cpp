// genzi generate --scene F|builtin:room --prompt TEXT --at x,y,z --out DIR [--body F.npz] [--vposer F] [--force]
// [--sd DIR --pose PATH [--clip DIR] [--dtype D] [--device D] [--variant V]] [--config F] [--set k=v]...: the
// whole pipeline into one run folder (genzi/pipeline/generate.h); template mode unless --sd is given. The model
// flags also take Hugging Face repo ids (org/name[@revision]), resolved offline in the local cache (nn/hf_cache.h).
//
// genzi demo [--out DIR]: the built-in furnished room, the stand-in body and template mode, three interactions
// (sit on the bench, lie on the bed, climb the stairs) with the demo's lighter config (configs/demo.yaml, compiled
// in), each into DIR/<name>/, and DIR/index.html linking their reports.
#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/builtin_configs.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/nn/hf_cache.h"
#include "genzi/pipeline/generate.h"
#include "genzi/scene/builtin_room.h"

namespace {

namespace fs = std::filesystem;
using namespace genzi;

struct GenerateArgs {
  std::string scene;
  std::string prompt;
  std::string at;
  std::string out;
  std::string body;
  std::string vposer;
  bool force = false;
  cli::ConfigFlags config;
  pipeline::ModelSelection models;
};

void print_summary(const pipeline::GenerateSummary& s) {
  std::printf("%s: %s (%.1f s)\nreport: %s\n", s.status.c_str(), s.message.c_str(), s.seconds, s.report.string().c_str());
}

void run_generate(const GenerateArgs& args) {
  pipeline::GenerateRequest request;
  request.scene = args.scene;
  request.prompt = args.prompt;
  request.point_file = cli::parse_vec3(args.at, "--at");
  request.out_dir = args.out;
  request.body_file = args.body;
  request.vposer_file = args.vposer;
  request.force = args.force;
  request.config = cli::resolve_config(args.config);
  request.models = args.models;
  // Hugging Face repo ids become their cache snapshots here, so the run (and its record) sees folders. Without --sd
  // nothing is resolved: the pipeline's own error says that --pose / --clip need it.
  if (args.models.real()) {
    request.models.sd_dir = nn::resolve_model_location(args.models.sd_dir, "--sd").string();
    request.models.pose_dir = nn::resolve_model_location(args.models.pose_dir, "--pose").string();
    request.models.clip_dir = nn::resolve_model_location(args.models.clip_dir, "--clip").string();
  }
  const pipeline::GenerateSummary summary = pipeline::generate(request);
  print_summary(summary);
  if (summary.status != "complete") throw Error("no result: " + summary.message, {.file = summary.report.string()});
}

// "key: demo value (default: X)" for every leaf the demo config sets.
void describe_changes(const YAML::Node& demo, const YAML::Node& defaults, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& item : demo) {
    const std::string key = prefix + item.first.as<std::string>();
    const YAML::Node base = defaults ? defaults[item.first.as<std::string>()] : YAML::Node();
    if (item.second.IsMap()) {
      describe_changes(item.second, base, key + ".", out);
      continue;
    }
    YAML::Emitter value, was;
    value << YAML::Flow << item.second;
    was << YAML::Flow << base;
    out.push_back(key + " = " + value.c_str() + " (default " + was.c_str() + ")");
  }
}

std::vector<std::string> demo_config_notes() {
  std::vector<std::string> notes{"configs/demo.yaml, a lighter config than the reference's so the demo runs in about two minutes"};
  describe_changes(YAML::Load(std::string(demo_config_yaml)), YAML::Load(std::string(default_config_yaml)), "", notes);
  return notes;
}

struct DemoInteraction {
  const char* name;
  const char* prompt;
  const char* anchor;
};
constexpr DemoInteraction kDemoInteractions[] = {
    {"sit_bench", "sitting on the bench", "bench_seat"},
    {"lie_bed", "lying on the bed", "bed_top"},
    {"climb_stairs", "climbing the stairs", "stairs_step1"},
};

Eigen::Vector3d anchor_point(const std::string& name) {
  for (const scene::RoomAnchor& anchor : scene::builtin_room_anchors())
    if (anchor.name == name) return anchor.point;
  throw Error("the built-in room has no such anchor", {.field = "anchor", .value = name});
}

void run_demo(const std::string& out, bool force) {
  const fs::path dir = out;
  std::string index = "<!doctype html><meta charset=\"utf-8\"><title>genzi demo</title><h1>genzi demo</h1>"
                      "<p><b>Template mode</b>: no image model was involved. Built-in room, generated stand-in body.</p><ul>";
  bool all_complete = true;
  // First, so that whoever waits knows where to look.
  std::printf("genzi demo: three interactions in template mode; reports will be in %s (index.html, <name>/report.html)\n",
              fs::absolute(dir).string().c_str());
  std::fflush(stdout);
  for (const DemoInteraction& d : kDemoInteractions) {
    std::printf("== %s: \"%s\"\n", d.name, d.prompt);
    pipeline::GenerateRequest request;
    request.scene = pipeline::kBuiltinRoom;
    request.prompt = d.prompt;
    request.point_file = anchor_point(d.anchor);
    request.out_dir = dir / d.name;
    request.force = force;
    request.config = Config::defaults();
    request.config.merge_yaml(demo_config_yaml, "configs/demo.yaml (built in)");
    request.config_notes = demo_config_notes();
    const pipeline::GenerateSummary summary = pipeline::generate(request);
    print_summary(summary);
    all_complete = all_complete && summary.status == "complete";
    index += std::string("<li><a href=\"") + d.name + "/report.html\">" + d.prompt + "</a>: " + summary.status + "</li>";
  }
  index += "</ul>\n";
  write_file_atomically(dir / "index.html", index);
  std::printf("demo reports: %s\n", (dir / "index.html").string().c_str());
  if (!all_complete) throw Error("a demo interaction gave no result", {.file = (dir / "index.html").string()});
}

}  // namespace

void add_generate_command(CLI::App& app) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* generate = app.add_subcommand("generate", "put a human into a scene from a prompt and a 3D point (the whole pipeline)");
  generate->add_option("--scene", args->scene, "scene file (glTF/GLB, OBJ, PLY, FBX) or builtin:room")->required();
  generate->add_option("--prompt", args->prompt, "what the person does, e.g. \"sitting on the bench\"")->required();
  generate->add_option("--at", args->at, "the interaction point x,y,z in the scene file's coordinates and units")->required();
  generate->add_option("--out", args->out, "run folder (resumed when it holds the same run)")->required();
  generate->add_option("--body", args->body, "SMPL-X model npz (default: the generated stand-in)");
  generate->add_option("--vposer", args->vposer, "VPoser V02_05 weights (.ckpt, .npz, .safetensors); without: axis-angle pose");
  generate->add_flag("--force", args->force, "start over when --out holds a run of another request or config");
  generate->add_option("--sd", args->models.sd_dir,
                       "real mode: a Stable Diffusion inpainting folder (diffusers layout) or a Hugging Face repo id "
                       "(org/name[@revision]) in the local cache; default: template mode");
  generate->add_option("--pose", args->models.pose_dir,
                       "real mode: a ViTPose folder (or its repo id) or a top-down ONNX file (needed with --sd)");
  generate->add_option("--clip", args->models.clip_dir,
                       "real mode: a CLIP folder (or its repo id); ranks the stage-0 fits by CLIP score");
  generate->add_option("--dtype", args->models.dtype, "real mode: fp32 | bf16 (CPU) | fp16 (CUDA)")
      ->check(CLI::IsMember({"fp32", "bf16", "fp16"}));
  generate->add_option("--device", args->models.device, "real mode: cpu | cuda | cuda:N");
  generate->add_option("--variant", args->models.variant, "real mode: weight variant of the SD folder (fp16)");
  cli::add_config_flags(*generate, args->config);
  generate->callback([args] { run_generate(*args); });
}

void add_demo_command(CLI::App& app) {
  auto out = std::make_shared<std::string>("runs/demo");
  auto force = std::make_shared<bool>(false);
  CLI::App* demo = app.add_subcommand("demo", "three interactions in the built-in room, template mode, no downloads");
  demo->add_option("--out", *out, "output folder (default runs/demo)");
  demo->add_flag("--force", *force, "start over when a folder holds a run of another version or config");
  demo->callback([out, force] { run_demo(*out, *force); });
}
