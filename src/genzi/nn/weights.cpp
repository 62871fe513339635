#include "genzi/nn/weights.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "genzi/core/error.h"
#include "genzi/core/safetensors.h"
#include "genzi/core/tensor_io.h"

namespace genzi::nn {
namespace {
// Enough lines to diagnose a wrong folder without flooding the terminal.
constexpr std::size_t kListedProblems = 24;
}  // namespace

std::string shape_list_text(const std::vector<std::int64_t>& shape) { return fmt::format("[{}]", fmt::join(shape, ", ")); }

Weights::Weights(const std::vector<std::filesystem::path>& files, at::ScalarType dtype, std::string what,
                 at::Device device)
    : dtype_(dtype), device_(device), what_(std::move(what)) {
  require(!files.empty(), "no weight files given", {.field = what_});
  for (const auto& path : files) {
    files_.push_back(std::make_unique<SafetensorsFile>(path));
    for (const SafetensorsEntry& entry : files_.back()->header().entries) {
      const auto [it, inserted] = index_.emplace(entry.name, Location{files_.size() - 1, entry.name});
      require(inserted, "tensor stored in two weight files",
              {.file = path.string(), .field = entry.name, .expected = "each tensor in one shard"});
    }
  }
}

Weights::~Weights() = default;

bool Weights::contains(const std::string& name) const { return index_.count(name) != 0; }

at::Tensor Weights::load(const Location& location) const {
  return load_tensor(*files_[location.file], location.name).to(device_, dtype_);
}

at::Tensor Weights::take_optional(const std::string& name, const std::vector<std::int64_t>& shape) {
  const auto it = index_.find(name);
  if (it == index_.end()) return {};
  used_.insert(it->second.name);
  const SafetensorsEntry* entry = files_[it->second.file]->find(it->second.name);
  if (entry->shape != shape) {
    problems_.push_back(fmt::format("{}: shape {}, expected {}", name, shape_list_text(entry->shape), shape_list_text(shape)));
    return at::zeros(shape, at::TensorOptions().dtype(dtype_).device(device_));
  }
  // Check-only mode: the shape is all a meta tensor holds, so the tensor's bytes are never touched.
  if (device_.is_meta()) return at::empty(shape, at::TensorOptions().dtype(dtype_).device(device_));
  return load(it->second);
}

at::Tensor Weights::take(const std::string& name, const std::vector<std::int64_t>& shape) {
  at::Tensor tensor = take_optional(name, shape);
  if (tensor.defined()) return tensor;
  problems_.push_back(fmt::format("{}: missing, expected {}", name, shape_list_text(shape)));
  return at::zeros(shape, at::TensorOptions().dtype(dtype_).device(device_));
}

void Weights::ignore(const std::string& name) { used_.insert(name); }

void Weights::alias(const std::string& current, const std::string& legacy) {
  if (index_.count(current) != 0) return;
  const auto it = index_.find(legacy);
  if (it != index_.end()) index_.emplace(current, it->second);
}

void Weights::finish() const {
  std::vector<std::string> problems = problems_;
  for (const auto& [name, location] : index_) {
    if (name == location.name && used_.count(name) == 0) problems.push_back(fmt::format("{}: unexpected tensor", name));
  }
  if (problems.empty()) return;
  std::string listed;
  for (std::size_t i = 0; i < problems.size() && i < kListedProblems; ++i) listed += "\n  " + problems[i];
  if (problems.size() > kListedProblems) listed += fmt::format("\n  ... and {} more", problems.size() - kListedProblems);
  std::vector<std::string> paths;
  for (const auto& file : files_) paths.push_back(file->path().string());
  throw Error(fmt::format("{} weights do not match the model its config describes ({} problems):{}", what_,
                          problems.size(), listed),
              {.file = fmt::format("{}", fmt::join(paths, ", ")), .expected = "the tensors the config implies"});
}

}  // namespace genzi::nn
