#include "genzi/nn/model_folder.h"

#include <fmt/format.h>

#include <set>

#include "genzi/core/log.h"

namespace genzi::nn {
namespace fs = std::filesystem;
namespace {

std::string weight_name(const std::string& stem, const std::string& variant, const std::string& extension) {
  return variant.empty() ? stem + extension : stem + "." + variant + extension;
}

// The shard files a "<name>.safetensors.index.json" maps tensors to.
std::vector<fs::path> shard_files(const fs::path& index_file) {
  const JsonConfig index = read_json_config(index_file);
  require(index.has("weight_map") && index.json().at("weight_map").is_object(), "shard index lacks its weight map",
          {.file = index_file.string(), .field = "weight_map", .expected = "an object of tensor name -> file"});
  std::set<std::string> names;
  for (const auto& [tensor, file] : index.json().at("weight_map").items()) {
    require(file.is_string(), "shard index entry is not a file name",
            {.file = index_file.string(), .field = "weight_map." + tensor, .expected = "a string"});
    names.insert(file.get<std::string>());
  }
  std::vector<fs::path> files;
  for (const std::string& name : names) {
    const fs::path shard = index_file.parent_path() / name;
    require(fs::is_regular_file(shard), "weight shard not found",
            {.file = shard.string(), .field = "weight_map", .expected = "the file the index names"});
    files.push_back(shard);
  }
  return files;
}

// The weights for one variant, or empty when the folder has none for it.
std::vector<fs::path> variant_weights(const fs::path& dir, const std::string& stem, const std::string& variant) {
  const fs::path single = dir / weight_name(stem, variant, ".safetensors");
  if (fs::is_regular_file(single)) return {single};
  const fs::path index = dir / weight_name(stem, variant, ".safetensors.index.json");
  if (fs::is_regular_file(index)) return shard_files(index);
  return {};
}

}  // namespace

ModelFiles find_model_files(const fs::path& dir, const std::string& stem, const std::string& variant,
                            const std::string& config_name) {
  require(fs::is_directory(dir), "model folder not found", {.file = dir.string(), .expected = "a folder"});
  JsonConfig config = read_json_config(dir / config_name);
  std::vector<fs::path> weights = variant_weights(dir, stem, variant);
  if (weights.empty() && variant.empty()) {
    weights = variant_weights(dir, stem, "fp16");
    if (!weights.empty()) log::info(fmt::format("{}: no full-precision weights, using the fp16 variant", dir.string()));
  }
  if (weights.empty()) {
    const bool has_pickle = fs::is_regular_file(dir / weight_name(stem, variant, ".bin"));
    throw Error(has_pickle ? "only PyTorch pickle weights (.bin) found; genzi reads safetensors (convert the folder, "
                             "e.g. with diffusers' save_pretrained(safe_serialization=True))"
                           : "model weights not found",
                {.file = dir.string(), .field = weight_name(stem, variant, ".safetensors"),
                 .expected = "a safetensors file or a *.safetensors.index.json with its shards"});
  }
  return {.dir = dir, .config = std::move(config), .weights = std::move(weights)};
}

fs::path PipelineFolder::component(const std::string& name) const {
  require(index.has(name), "pipeline folder lacks a component",
          {.file = index.file().string(), .field = name, .expected = fmt::format("a '{}' entry and folder", name)});
  const fs::path dir = root / name;
  require(fs::is_directory(dir), "component folder not found",
          {.file = dir.string(), .field = name, .expected = "the folder model_index.json lists"});
  return dir;
}

PipelineFolder open_pipeline_folder(const fs::path& root) {
  require(fs::is_directory(root), "pipeline folder not found", {.file = root.string(), .expected = "a diffusers folder"});
  JsonConfig index = read_json_config(root / "model_index.json");
  std::string pipeline_class = index.require<std::string>("_class_name");
  return {.root = root, .index = std::move(index), .pipeline_class = std::move(pipeline_class)};
}

}  // namespace genzi::nn
