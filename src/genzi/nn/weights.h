#pragma once
// The tensors of a checkpoint (one or more safetensors files), handed out by name to the network that
// builds itself from them. Loading is strict: every `take` checks the shape, and `finish` throws one error
// listing every missing, mis-shaped and unused tensor, so a wrong folder is diagnosed in one go.
#include <ATen/ATen.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "genzi/nn/model_folder.h"

namespace genzi {
class SafetensorsFile;
}

namespace genzi::nn {

class Weights {
 public:
  // `what` names the model in errors ("unet", "text_encoder"). Tensors are converted to `dtype` and moved to
  // `device` as taken, so a network is built where it runs and never needs moving afterwards. On the meta
  // device (at::kMeta) nothing is read: building a network there checks every name and shape only.
  Weights(const std::vector<std::filesystem::path>& files, at::ScalarType dtype, std::string what,
          at::Device device = at::kCPU);
  ~Weights();
  Weights(const Weights&) = delete;
  Weights& operator=(const Weights&) = delete;

  at::ScalarType dtype() const { return dtype_; }
  at::Device device() const { return device_; }
  const std::string& what() const { return what_; }
  bool contains(const std::string& name) const;

  // The tensor `name`, which must have `shape`. A missing or mis-shaped tensor is recorded and a zero
  // tensor of `shape` returned, so that building goes on and `finish` can report every problem at once.
  at::Tensor take(const std::string& name, const std::vector<std::int64_t>& shape);
  // Like take, but an absent tensor is not a problem (returns an undefined tensor).
  at::Tensor take_optional(const std::string& name, const std::vector<std::int64_t>& shape);
  // A tensor the network does not use (e.g. transformers' position_ids buffer): not reported as unused.
  void ignore(const std::string& name);
  // Checkpoints written by older libraries store `legacy` where current ones store `current`
  // (e.g. the VAE's query/key/value/proj_attn): a take of `current` then reads `legacy`.
  void alias(const std::string& current, const std::string& legacy);

  // Throws genzi::Error listing the problems, naming the files; does nothing when there are none.
  void finish() const;

 private:
  struct Location {
    std::size_t file = 0;
    std::string name;
  };
  at::Tensor load(const Location& location) const;

  std::vector<std::unique_ptr<SafetensorsFile>> files_;
  std::map<std::string, Location> index_;
  std::set<std::string> used_;
  std::vector<std::string> problems_;
  at::ScalarType dtype_;
  at::Device device_;
  std::string what_;
};

// A shape for error messages: "[320, 9, 3, 3]".
std::string shape_list_text(const std::vector<std::int64_t>& shape);

// The one way a transformers single-model folder (config.json + model.safetensors) is loaded: `build(config,
// weights)` makes the network from the folder's config, taking its tensors; whatever it leaves is an error.
template <class Build>
auto load_model_folder(const std::filesystem::path& dir, const std::string& what, at::ScalarType dtype,
                       at::Device device, Build&& build) {
  const ModelFiles files = find_model_files(dir, "model");
  Weights weights(files.weights, dtype, what, device);
  auto model = build(files.config, weights);
  weights.finish();
  return model;
}

}  // namespace genzi::nn
