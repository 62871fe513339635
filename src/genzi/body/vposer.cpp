#include "genzi/body/vposer.h"

#include <torch/types.h>

#include <algorithm>
#include <cctype>

#include "genzi/body/rotations.h"
#include "genzi/body/torch_checkpoint.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"
#include "genzi/core/tensor_io.h"

namespace genzi::body {
namespace {

namespace fs = std::filesystem;

constexpr double kLeakySlope = 0.01;    // nn.LeakyReLU() default
constexpr double kBatchNormEps = 1e-5;  // nn.BatchNorm1d default

std::string shape_text(at::IntArrayRef shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? ", " : "") + std::to_string(shape[i]);
  return out + "]";
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

std::map<std::string, at::Tensor> read_state_dict(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!fs::exists(path)) throw Error("VPoser weights not found", {.file = path.string()});
  if (ext == ".ckpt") return read_torch_checkpoint_tensors(path, "state_dict");
  if (ext == ".safetensors") return load_safetensors(path);
  if (ext == ".npz") {
    std::map<std::string, at::Tensor> out;
    for (const auto& [key, array] : read_npz(path)) out.emplace(key, to_tensor(array));
    return out;
  }
  throw Error("unknown VPoser weights format", {.file = path.string(), .field = "extension", .value = ext,
                                                .expected = ".ckpt, .npz or .safetensors"});
}

}  // namespace

const std::vector<VposerWeightSpec>& vposer_weight_specs() {
  static const std::vector<VposerWeightSpec> specs = {
    {"encoder_net.1.weight", {63}},          {"encoder_net.1.bias", {63}},
    {"encoder_net.1.running_mean", {63}},    {"encoder_net.1.running_var", {63}},
    {"encoder_net.1.num_batches_tracked", {}},
    {"encoder_net.2.weight", {512, 63}},     {"encoder_net.2.bias", {512}},
    {"encoder_net.4.weight", {512}},         {"encoder_net.4.bias", {512}},
    {"encoder_net.4.running_mean", {512}},   {"encoder_net.4.running_var", {512}},
    {"encoder_net.4.num_batches_tracked", {}},
    {"encoder_net.6.weight", {512, 512}},    {"encoder_net.6.bias", {512}},
    {"encoder_net.7.weight", {512, 512}},    {"encoder_net.7.bias", {512}},
    {"encoder_net.8.mu.weight", {32, 512}},  {"encoder_net.8.mu.bias", {32}},
    {"encoder_net.8.logvar.weight", {32, 512}}, {"encoder_net.8.logvar.bias", {32}},
    {"decoder_net.0.weight", {512, 32}},     {"decoder_net.0.bias", {512}},
    {"decoder_net.3.weight", {512, 512}},    {"decoder_net.3.bias", {512}},
    {"decoder_net.5.weight", {126, 512}},    {"decoder_net.5.bias", {126}},
  };
  return specs;
}

Vposer Vposer::load(const fs::path& path, const VposerOptions& options) {
  return from_state_dict(read_state_dict(path), path.string(), options);
}

Vposer Vposer::from_state_dict(const std::map<std::string, at::Tensor>& state_dict, const std::string& origin,
                               const VposerOptions& options) {
  require(options.dtype == at::kFloat || options.dtype == at::kDouble, "VPoser runs in float32 or float64",
          {.file = origin, .field = "dtype", .value = c10::toString(options.dtype)});
  const bool prefixed = std::any_of(state_dict.begin(), state_dict.end(), [](const auto& entry) {
    return entry.first.rfind(kVposerKeyPrefix, 0) == 0;
  });
  std::map<std::string, at::Tensor> model;
  for (const auto& [key, tensor] : state_dict) {
    if (!prefixed) {
      model.emplace(key, tensor);
    } else if (key.rfind(kVposerKeyPrefix, 0) == 0) {
      model.emplace(key.substr(kVposerKeyPrefix.size()), tensor);
    }
  }
  const std::string prefix = prefixed ? std::string(kVposerKeyPrefix) : "";

  std::vector<std::string> missing, unexpected, wrong;
  std::map<std::string, at::Tensor> weights;
  for (const auto& spec : vposer_weight_specs()) {
    const std::string name(spec.name);
    const auto it = model.find(name);
    if (it == model.end()) {
      missing.push_back(prefix + name);
      continue;
    }
    const at::Tensor& t = it->second;
    const bool counter = name.ends_with("num_batches_tracked");
    if (t.sizes() != at::IntArrayRef(spec.shape)) {
      wrong.push_back(prefix + name + " has shape " + shape_text(t.sizes()) + ", expected " + shape_text(spec.shape));
    } else if (!counter && !t.is_floating_point()) {
      wrong.push_back(prefix + name + " has dtype " + std::string(c10::toString(t.scalar_type())) +
                      ", expected floating point");
    }
    if (!counter) weights.emplace(name, t.detach().to(options.device, options.dtype).contiguous());
  }
  for (const auto& [name, tensor] : model) {
    const auto& specs = vposer_weight_specs();
    const bool known = std::any_of(specs.begin(), specs.end(), [&](const auto& s) { return s.name == name; });
    if (!known) unexpected.push_back(prefix + name);
  }
  if (!missing.empty() || !unexpected.empty() || !wrong.empty()) {
    std::vector<std::string> problems;
    if (!missing.empty()) problems.push_back("missing: " + join(missing));
    if (!unexpected.empty()) problems.push_back("unexpected: " + join(unexpected));
    if (!wrong.empty()) problems.push_back(join(wrong));
    throw Error("weights do not match VPoser V02_05", {.file = origin, .field = "state_dict", .value = join(problems),
                                                       .expected = "the 26 tensors of the V02_05 checkpoint"});
  }
  return Vposer(std::move(weights), options);
}

at::Tensor Vposer::linear(const at::Tensor& x, const std::string& layer) const {
  return at::linear(x, weights_.at(layer + ".weight"), weights_.at(layer + ".bias"));
}

at::Tensor Vposer::batch_norm(const at::Tensor& x, const std::string& layer) const {
  return at::batch_norm(x, weights_.at(layer + ".weight"), weights_.at(layer + ".bias"),
                        weights_.at(layer + ".running_mean"), weights_.at(layer + ".running_var"),
                        /*training=*/false, /*momentum=*/0.0, kBatchNormEps, /*cudnn_enabled=*/true);
}

void Vposer::check_input(const at::Tensor& x, const char* what) const {
  require(x.defined() && x.scalar_type() == options_.dtype && x.device() == options_.device,
          std::string("VPoser ") + what + " must have the weights' dtype and device",
          {.field = what, .value = x.defined() ? std::string(c10::toString(x.scalar_type())) + " on " + x.device().str()
                                               : "undefined",
           .expected = std::string(c10::toString(options_.dtype)) + " on " + options_.device.str()});
}

VposerPose Vposer::decode(const at::Tensor& z) const {
  check_input(z, "latent");
  require(z.dim() == 2 && z.size(1) == kVposerLatentDim, "VPoser latent has the wrong shape",
          {.field = "latent", .value = shape_text(z.sizes()), .expected = "(B, 32)"});
  at::Tensor x = at::leaky_relu(linear(z, "decoder_net.0"), kLeakySlope);
  x = at::leaky_relu(linear(x, "decoder_net.3"), kLeakySlope);
  x = linear(x, "decoder_net.5");  // (B, 126): 21 continuous 6D rotations
  VposerPose pose;
  pose.pose_body_matrot = rotation_6d_to_matrix(x.view({z.size(0), kVposerNumJoints, 6}));
  pose.pose_body = matrix_to_axis_angle(pose.pose_body_matrot);
  return pose;
}

VposerPosterior Vposer::encode(const at::Tensor& pose_body) const {
  check_input(pose_body, "pose");
  const bool flat = pose_body.dim() == 2 && pose_body.size(1) == kVposerPoseDim;
  const bool joints = pose_body.dim() == 3 && pose_body.size(1) == kVposerNumJoints && pose_body.size(2) == 3;
  require(flat || joints, "VPoser pose has the wrong shape",
          {.field = "pose", .value = shape_text(pose_body.sizes()), .expected = "(B, 63) or (B, 21, 3)"});
  at::Tensor x = batch_norm(pose_body.reshape({pose_body.size(0), kVposerPoseDim}), "encoder_net.1");
  x = at::leaky_relu(linear(x, "encoder_net.2"), kLeakySlope);
  x = batch_norm(x, "encoder_net.4");
  // No activation between these two layers in V02_05.
  x = linear(linear(x, "encoder_net.6"), "encoder_net.7");
  return {linear(x, "encoder_net.8.mu"), at::softplus(linear(x, "encoder_net.8.logvar"))};
}

}  // namespace genzi::body
