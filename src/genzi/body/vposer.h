#pragma once
// VPoser v2 (human_body_prior V02_05, model-facts §5) in eval mode: BatchNorm with its running statistics,
// no dropout, LeakyReLU(0.01), softplus scale. The decoder maps a 32-d latent to the 21 SMPL-X body joint
// rotations (joints 1..21); the encoder maps a 63-d axis-angle body pose to a Normal(mean, scale).
//
// Weights use the checkpoint's own names with the `vp_model.` prefix stripped (encoder_net.1.weight, ...,
// decoder_net.5.bias; the 26 tensors of vposer_weight_specs()). Accepted files, chosen by extension:
//   .ckpt         the official PyTorch-Lightning checkpoint (V02_05_epoch=13_val_loss=0.03.ckpt), read
//                 without Python (torch_checkpoint.h);
//   .npz          an export of its state_dict, e.g.
//                   python -c "import torch, numpy as np; sd=torch.load('V02_05_epoch=13_val_loss=0.03.ckpt',
//                   map_location='cpu')['state_dict']; np.savez('vposer_v2.npz', **{k: v.numpy() for k, v in
//                   sd.items() if k.startswith('vp_model.')})"
//   .safetensors  the same tensors in safetensors.
// Keys may carry the `vp_model.` prefix or not. When any key has it, only prefixed keys are model weights and
// the rest (the trainer's body-model buffers) are ignored, as the reference's prefix filter does.
// Loading is strict: every expected weight present with its shape, and no unexpected model key.
#include <ATen/core/Tensor.h>
#include <c10/core/Device.h>
#include <c10/core/ScalarType.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace genzi::body {

inline constexpr int64_t kVposerLatentDim = 32;
inline constexpr int64_t kVposerHiddenDim = 512;
inline constexpr int64_t kVposerNumJoints = 21;                       // SMPL-X joints 1..21
inline constexpr int64_t kVposerPoseDim = kVposerNumJoints * 3;        // 63
inline constexpr std::string_view kVposerKeyPrefix = "vp_model.";

struct VposerWeightSpec {
  std::string_view name;          // without the vp_model. prefix
  std::vector<int64_t> shape;     // empty: a scalar
};
// The V02_05 state dict (../manifests/vposer_v2_ckpt_state_dict.tsv), in checkpoint order.
const std::vector<VposerWeightSpec>& vposer_weight_specs();

struct VposerOptions {
  c10::Device device = c10::kCPU;
  c10::ScalarType dtype = c10::kFloat;  // float32 or float64
};

struct VposerPose {
  at::Tensor pose_body_matrot;  // (B, 21, 3, 3)
  at::Tensor pose_body;         // (B, 21, 3) axis-angle
};

struct VposerPosterior {
  at::Tensor mean;   // (B, 32)
  at::Tensor scale;  // (B, 32), softplus of the "logvar" layer
};

class Vposer {
 public:
  // Reads .ckpt, .npz or .safetensors (by extension) and checks it; throws genzi::Error naming the file.
  static Vposer load(const std::filesystem::path& path, const VposerOptions& options = {});
  // The same check on tensors already in memory; `origin` names them in errors.
  static Vposer from_state_dict(const std::map<std::string, at::Tensor>& state_dict, const std::string& origin,
                                const VposerOptions& options = {});

  // z (B, 32) -> the body pose. Differentiable in z; z must have the weights' dtype and device.
  VposerPose decode(const at::Tensor& z) const;
  // pose (B, 63) or (B, 21, 3) axis-angle -> the posterior. Differentiable in the pose.
  VposerPosterior encode(const at::Tensor& pose_body) const;

  // The loaded weights, by unprefixed name (read-only: they never require grad).
  const std::map<std::string, at::Tensor>& weights() const { return weights_; }
  const VposerOptions& options() const { return options_; }

 private:
  Vposer(std::map<std::string, at::Tensor> weights, VposerOptions options)
      : weights_(std::move(weights)), options_(options) {}
  at::Tensor linear(const at::Tensor& x, const std::string& layer) const;
  at::Tensor batch_norm(const at::Tensor& x, const std::string& layer) const;
  void check_input(const at::Tensor& x, const char* what) const;

  std::map<std::string, at::Tensor> weights_;
  VposerOptions options_;
};

}  // namespace genzi::body
