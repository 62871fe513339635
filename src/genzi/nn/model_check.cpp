#include "genzi/nn/model_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <functional>
#include <optional>

#include "genzi/core/error.h"
#include "genzi/core/safetensors.h"
#include "genzi/nn/autoencoder_kl.h"
#include "genzi/nn/clip_model.h"
#include "genzi/nn/clip_text_model.h"
#include "genzi/nn/clip_tokenizer.h"
#include "genzi/nn/model_folder.h"
#include "genzi/nn/scheduler.h"
#include "genzi/nn/vitpose.h"
#include "genzi/nn/weights.h"

namespace genzi::nn {
namespace fs = std::filesystem;
namespace {

// The pipeline components genzi loads, in the order they are checked, with the classes it can build them as.
struct UsedComponent {
  const char* name;
  std::vector<std::string> classes;
};
const std::vector<UsedComponent>& used_components() {
  static const std::vector<UsedComponent> components = {
      {"tokenizer", {"CLIPTokenizer", "CLIPTokenizerFast"}},
      {"text_encoder", {"CLIPTextModel"}},
      {"unet", {"UNet2DConditionModel"}},
      {"vae", {"AutoencoderKL"}},
      {"scheduler", {}},  // any class: genzi runs its own schedulers from the config's fields
  };
  return components;
}

std::string upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

bool is_float(DType dtype) {
  return dtype == DType::f32 || dtype == DType::f16 || dtype == DType::bf16 || dtype == DType::f64;
}

// The message of whatever a check threw, so one failing step becomes one reported problem.
std::string problem_text(const std::function<void()>& step) {
  try {
    step();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    // torch's own errors: a network constructor computing with an op the meta device lacks lands here.
    return fmt::format("internal error while checking: {}", e.what());
  }
  return {};
}

ComponentCheck new_check(const std::string& name, const std::string& model, const fs::path& dir) {
  ComponentCheck check;
  check.name = name;
  check.model = model;
  check.dir = dir;
  return check;
}

void record(ComponentCheck& check, const std::function<void()>& step) {
  std::string problem = problem_text(step);
  if (!problem.empty()) check.problems.push_back(std::move(problem));
}

// dtypes and parameter count from the headers; integer tensors are refused where the network wants floats
// (transformers' position_ids buffer, which the loaders ignore, is one integer tensor checkpoints hold).
void read_headers(ComponentCheck& check) {
  for (const fs::path& path : check.weight_files) {
    record(check, [&] {
      const SafetensorsFile file(path);
      for (const SafetensorsEntry& entry : file.header().entries) {
        ++check.dtypes[upper(dtype_name(entry.dtype))];
        // BatchNorm's num_batches_tracked (ViTPose's classic head) is the other: a training counter.
        const bool buffer = entry.name.ends_with("position_ids") || entry.name.ends_with("num_batches_tracked");
        if (!is_float(entry.dtype) && !buffer) {
          check.problems.push_back(fmt::format("{}: stored as {}, expected a float dtype (F32, F16 or BF16) ({})",
                                               entry.name, upper(dtype_name(entry.dtype)), path.string()));
        }
        if (is_float(entry.dtype)) {
          std::int64_t count = 1;
          for (const std::int64_t size : entry.shape) count *= size;
          check.parameters += count;
        }
      }
    });
  }
}

// Finds the config and weights, then builds the network on the meta device from them (`build` reads the
// config and constructs it); Weights::finish then lists every missing, mis-shaped and unexpected tensor.
ComponentCheck check_network(const std::string& name, const std::string& model, const fs::path& dir,
                             const std::string& stem, const std::function<void(const ModelFiles&, Weights&)>& build) {
  ComponentCheck check = new_check(name, model, dir);
  std::optional<ModelFiles> files;
  record(check, [&] { files = find_model_files(dir, stem); });
  if (!files) return check;
  check.weight_files = files->weights;
  read_headers(check);
  record(check, [&] {
    Weights weights(files->weights, at::kFloat, name, at::kMeta);
    build(*files, weights);
    weights.finish();
  });
  return check;
}

std::string clip_kind(const ClipConfig& config) {
  const ClipVisionConfig& vision = config.vision;
  if (vision.patch_size == 32 && vision.hidden_size == 768 && vision.image_size == 224 && config.projection_dim == 512)
    return "CLIP ViT-B/32";
  return "CLIPModel (other)";
}

// ViTPose or ViTPose+ (mixture-of-experts) and the ViT size its width gives (S 384, B 768, L 1024, H 1280).
std::string vitpose_kind(const VitPoseConfig& config) {
  const std::string family = config.backbone.mixture_of_experts() ? "ViTPose+" : "ViTPose";
  switch (config.backbone.hidden_size) {
    case 384: return family + "-S";
    case 768: return family + "-B";
    case 1024: return family + "-L";
    case 1280: return family + "-H";
    default: return family + " (other)";
  }
}

ComponentCheck check_vitpose(const fs::path& dir, std::string& kind) {
  std::optional<VitPoseConfig> shape;
  ComponentCheck check = check_network("vitpose", "VitPoseForPoseEstimation", dir, "model",
                                       [&](const ModelFiles& files, Weights& weights) {
                                         const VitPoseConfig config = vitpose_config_from_json(files.config);
                                         shape = config;
                                         kind = vitpose_kind(config);
                                         load_vitpose_weights(weights, config);
                                       });
  if (shape) {
    const VitPoseBackboneConfig& b = shape->backbone;
    check.notes.push_back(fmt::format("input {}x{}, patch {}x{}, hidden_size {}, {} layers (heatmaps from stage {}), "
                                      "{} keypoints, {} decoder",
                                      b.image_height, b.image_width, b.patch_height, b.patch_width, b.hidden_size,
                                      b.num_hidden_layers, b.output_stage, shape->num_labels,
                                      shape->use_simple_decoder ? "simple" : "classic"));
    if (b.mixture_of_experts()) {
      check.notes.push_back(fmt::format("{} experts (part_features {}): pose estimation takes a dataset index 0 to {}",
                                        b.num_experts, b.part_features, b.num_experts - 1));
    }
  }
  return check;
}

struct PipelineShapes {
  std::optional<UNet2DConditionConfig> unet;
  std::optional<ClipTextConfig> text;
  std::optional<AutoencoderKlConfig> vae;
};

ComponentCheck check_unet(const std::string& name, const fs::path& dir, PipelineShapes& shapes) {
  ComponentCheck check = check_network(name, "UNet2DConditionModel", dir, "diffusion_pytorch_model",
                                       [&](const ModelFiles& files, Weights& weights) {
                                         UNet2DConditionConfig config = read_unet_config(files.config);
                                         shapes.unet = config;
                                         UNet2DCondition unet(std::move(config), weights);
                                       });
  if (shapes.unet) {
    check.notes.push_back(fmt::format("{}: in_channels {}, cross_attention_dim {}, {} projections",
                                      unet_kind(*shapes.unet), shapes.unet->in_channels,
                                      shapes.unet->cross_attention_dim.empty() ? 0 : shapes.unet->cross_attention_dim[0],
                                      shapes.unet->use_linear_projection ? "linear" : "conv"));
  }
  return check;
}

ComponentCheck check_vae(const std::string& name, const fs::path& dir, PipelineShapes& shapes) {
  ComponentCheck check = check_network(name, "AutoencoderKL", dir, "diffusion_pytorch_model",
                                       [&](const ModelFiles& files, Weights& weights) {
                                         AutoencoderKlConfig config = autoencoder_kl_config_from_json(files.config);
                                         shapes.vae = config;
                                         AutoencoderKL vae(std::move(config), weights);
                                       });
  if (shapes.vae) check.notes.push_back(fmt::format("latent_channels {}", shapes.vae->latent_channels));
  return check;
}

ComponentCheck check_text_encoder(const std::string& name, const fs::path& dir, PipelineShapes& shapes) {
  ComponentCheck check = check_network(name, "CLIPTextModel", dir, "model", [&](const ModelFiles& files, Weights& weights) {
    const ClipTextConfig config = clip_text_config_from_json(files.config);
    shapes.text = config;
    load_clip_text_transformer(weights, "text_model.", config);
  });
  if (shapes.text) {
    check.notes.push_back(fmt::format("hidden_size {}, {} layers, vocab_size {}", shapes.text->hidden_size,
                                      shapes.text->num_hidden_layers, shapes.text->vocab_size));
  }
  return check;
}

ComponentCheck check_clip(const fs::path& dir, std::string& kind) {
  return check_network("clip", "CLIPModel", dir, "model", [&](const ModelFiles& files, Weights& weights) {
    const ClipConfig config = clip_config_from_json(files.config);
    kind = clip_kind(config);
    load_clip_model_weights(weights, config);
  });
}

ComponentCheck check_tokenizer(const fs::path& dir) {
  ComponentCheck check = new_check("tokenizer", "CLIPTokenizer", dir);
  record(check, [&] {
    const ClipTokenizer tokenizer = ClipTokenizer::load(dir);
    check.notes.push_back(fmt::format("vocabulary {}, {} merges, max length {}", tokenizer.vocab_size(),
                                      tokenizer.merge_count(), tokenizer.model_max_length()));
  });
  return check;
}

// genzi runs its own schedulers (either kind, chosen by the user) from the folder's config fields: both must
// accept them.
ComponentCheck check_scheduler(const fs::path& dir) {
  ComponentCheck check = new_check("scheduler", "scheduler config", dir);
  const fs::path file = dir / "scheduler_config.json";
  if (!fs::exists(file)) {
    check.problems.push_back(fmt::format("missing {}", file.string()));
    return check;
  }
  for (const char* kind : {"dpm_solver_multistep", "ddim"}) record(check, [&] { load_scheduler(file, kind); });
  return check;
}

// The components must agree with each other for the pipeline to run.
void check_agreement(const PipelineShapes& shapes, ModelCheckReport& report) {
  if (shapes.unet && shapes.text) {
    for (const std::int64_t dim : shapes.unet->cross_attention_dim) {
      if (dim != shapes.text->hidden_size) {
        report.problems.push_back(fmt::format("unet cross_attention_dim {} differs from the text_encoder hidden_size {}",
                                              dim, shapes.text->hidden_size));
        break;
      }
    }
  }
  if (shapes.unet && shapes.vae) {
    const std::int64_t latent = shapes.vae->latent_channels;
    if (shapes.unet->out_channels != latent) {
      report.problems.push_back(fmt::format("unet out_channels {} differs from the vae latent_channels {}",
                                            shapes.unet->out_channels, latent));
    }
    if (is_inpainting_unet(*shapes.unet) && shapes.unet->in_channels != 2 * latent + 1) {
      report.problems.push_back(fmt::format("unet in_channels {} is not latents + mask + masked latents ({})",
                                            shapes.unet->in_channels, 2 * latent + 1));
    }
  }
}

std::string index_class(const nlohmann::json& entry) {
  if (entry.is_array() && entry.size() == 2 && entry[1].is_string()) return entry[1].get<std::string>();
  return {};
}

void check_pipeline(ModelCheckReport& report) {
  report.layout = "pipeline";
  std::optional<PipelineFolder> folder;
  const std::string opened = problem_text([&] { folder = open_pipeline_folder(report.dir); });
  if (!folder) {
    report.problems.push_back(opened);
    return;
  }
  const nlohmann::json& index = folder->index.json();
  const std::string index_file = (report.dir / "model_index.json").string();
  PipelineShapes shapes;
  for (const UsedComponent& used : used_components()) {
    const std::string name = used.name;
    if (!index.contains(name) || index_class(index[name]).empty()) {
      report.problems.push_back(fmt::format("component {} missing: {} does not list it", name, index_file));
      continue;
    }
    const std::string cls = index_class(index[name]);
    const fs::path dir = report.dir / name;
    if (!fs::is_directory(dir)) {
      report.problems.push_back(fmt::format("component {} missing: no folder {}", name, dir.string()));
      continue;
    }
    if (!used.classes.empty() && std::find(used.classes.begin(), used.classes.end(), cls) == used.classes.end()) {
      report.problems.push_back(fmt::format("component {} is a {}, which genzi cannot load ({})", name, cls, index_file));
      continue;
    }
    ComponentCheck check;
    if (name == "tokenizer") check = check_tokenizer(dir);
    else if (name == "text_encoder") check = check_text_encoder(name, dir, shapes);
    else if (name == "unet") check = check_unet(name, dir, shapes);
    else if (name == "vae") check = check_vae(name, dir, shapes);
    else check = check_scheduler(dir);
    if (name == "scheduler") check.notes.push_back(fmt::format("folder's class {}", cls));
    report.components.push_back(std::move(check));
  }
  for (const auto& [name, entry] : index.items()) {
    if (name.starts_with("_") || !entry.is_array()) continue;  // settings such as requires_safety_checker
    const bool used = std::any_of(used_components().begin(), used_components().end(),
                                  [&](const UsedComponent& c) { return name == c.name; });
    if (!used) report.ignored.push_back(index_class(entry).empty() ? name : fmt::format("{} ({})", name, index_class(entry)));
  }
  check_agreement(shapes, report);
  if (shapes.unet) {
    report.kind = unet_kind(*shapes.unet);
    if (!is_inpainting_unet(*shapes.unet)) {
      report.problems.push_back(fmt::format("not usable for inpainting: the unet has in_channels {}, genzi needs 9",
                                            shapes.unet->in_channels));
    }
  } else {
    report.kind = folder->pipeline_class.empty() ? "diffusers pipeline" : folder->pipeline_class;
  }
}

void check_single_model(ModelCheckReport& report) {
  report.layout = "model";
  std::optional<JsonConfig> config;
  const std::string read = problem_text([&] { config = read_json_config(report.dir / "config.json"); });
  if (!config) {
    report.problems.push_back(read);
    return;
  }
  const nlohmann::json& json = config->json();
  std::string architecture;
  if (json.contains("architectures") && json["architectures"].is_array() && !json["architectures"].empty() &&
      json["architectures"][0].is_string()) {
    architecture = json["architectures"][0].get<std::string>();
  }
  const std::string class_name = config->get<std::string>("_class_name", "");
  PipelineShapes shapes;
  if (architecture == "CLIPModel") {
    report.kind = "CLIPModel";
    report.components.push_back(check_clip(report.dir, report.kind));
  } else if (architecture == "CLIPTextModel") {
    report.kind = "CLIPTextModel";
    report.components.push_back(check_text_encoder("text_encoder", report.dir, shapes));
  } else if (architecture == "VitPoseForPoseEstimation") {
    report.kind = "VitPoseForPoseEstimation";
    report.components.push_back(check_vitpose(report.dir, report.kind));
  } else if (class_name == "UNet2DConditionModel") {
    report.components.push_back(check_unet("unet", report.dir, shapes));
    report.kind = shapes.unet ? fmt::format("UNet2DConditionModel ({})", unet_kind(*shapes.unet)) : class_name;
  } else if (class_name == "AutoencoderKL") {
    report.kind = "AutoencoderKL";
    report.components.push_back(check_vae("vae", report.dir, shapes));
  } else {
    report.kind = "unknown";
    report.problems.push_back(fmt::format(
        "{} describes no model genzi knows (architectures \"{}\", _class_name \"{}\"): expected CLIPModel, CLIPTextModel, "
        "VitPoseForPoseEstimation, UNet2DConditionModel or AutoencoderKL",
        config->file().string(), architecture, class_name));
  }
}

}  // namespace

bool ModelCheckReport::ok() const {
  return problems.empty() && std::all_of(components.begin(), components.end(), [](const auto& c) { return c.ok(); });
}

bool is_inpainting_unet(const UNet2DConditionConfig& config) { return config.in_channels == 9; }

std::string unet_kind(const UNet2DConditionConfig& config) {
  const bool uniform = !config.cross_attention_dim.empty() &&
                       std::all_of(config.cross_attention_dim.begin(), config.cross_attention_dim.end(),
                                   [&](std::int64_t d) { return d == config.cross_attention_dim[0]; });
  const std::int64_t cross = uniform ? config.cross_attention_dim[0] : 0;
  if (config.in_channels == 9) {
    if (cross == 768 && !config.use_linear_projection) return "SD1.5-inpainting";
    if (cross == 1024 && config.use_linear_projection) return "SD2-inpainting";
    return "SD inpainting (other)";
  }
  if (config.in_channels == 4) return "SD text-to-image";
  return fmt::format("UNet (in_channels {})", config.in_channels);
}

ModelCheckReport check_model_folder(const fs::path& dir) {
  ModelCheckReport report;
  report.dir = dir;
  if (!fs::is_directory(dir)) {
    report.layout = "unknown";
    report.problems.push_back(fmt::format("{}: not a folder", dir.string()));
  } else if (fs::exists(dir / "model_index.json")) {
    check_pipeline(report);
  } else if (fs::exists(dir / "config.json")) {
    check_single_model(report);
  } else {
    report.layout = "unknown";
    report.problems.push_back(
        fmt::format("{} holds neither model_index.json (a diffusers pipeline) nor config.json (one model)", dir.string()));
  }
  return report;
}

std::string format_report(const ModelCheckReport& report) {
  std::string text = fmt::format("{}: {} ({})\n", report.dir.string(), report.kind.empty() ? "?" : report.kind, report.layout);
  std::size_t count = report.problems.size();
  for (const ComponentCheck& c : report.components) {
    text += fmt::format("  {} [{}]: {}\n", c.name, c.model, c.ok() ? "ok" : "PROBLEMS");
    for (const std::string& note : c.notes) text += fmt::format("    {}\n", note);
    if (!c.weight_files.empty()) {
      std::string dtypes;
      for (const auto& [dtype, tensors] : c.dtypes) dtypes += fmt::format("{}{} ×{}", dtypes.empty() ? "" : ", ", dtype, tensors);
      text += fmt::format("    {} parameters; dtypes {}\n", c.parameters, dtypes);
      for (const fs::path& file : c.weight_files) text += fmt::format("    weights {}\n", file.string());
    }
    for (const std::string& problem : c.problems) text += fmt::format("    problem: {}\n", problem);
    count += c.problems.size();
  }
  for (const std::string& name : report.ignored) text += fmt::format("  {}: ignored (genzi does not use it)\n", name);
  for (const std::string& problem : report.problems) text += fmt::format("  problem: {}\n", problem);
  text += report.ok() ? "OK\n" : fmt::format("FAILED: {} problem{}\n", count, count == 1 ? "" : "s");
  return text;
}

nlohmann::json report_json(const ModelCheckReport& report) {
  nlohmann::json components = nlohmann::json::array();
  for (const ComponentCheck& c : report.components) {
    nlohmann::json files = nlohmann::json::array();
    for (const fs::path& file : c.weight_files) files.push_back(file.string());
    components.push_back({{"name", c.name},
                          {"model", c.model},
                          {"dir", c.dir.string()},
                          {"ok", c.ok()},
                          {"problems", c.problems},
                          {"notes", c.notes},
                          {"parameters", c.parameters},
                          {"dtypes", c.dtypes},
                          {"weight_files", files}});
  }
  return {{"dir", report.dir.string()}, {"layout", report.layout},   {"kind", report.kind},
          {"ok", report.ok()},          {"components", components}, {"ignored", report.ignored},
          {"problems", report.problems}};
}

}  // namespace genzi::nn
