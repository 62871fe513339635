#include "genzi/nn/vitpose.h"

#include <utility>
#include <vector>

#include "genzi/nn/model_folder.h"

namespace genzi::nn {
namespace {

// The classic head's width, fixed in transformers (not a config field).
constexpr std::int64_t kClassicChannels = 256;

BatchNorm2d load_batch_norm(Weights& weights, const std::string& prefix, std::int64_t channels) {
  // num_batches_tracked only matters for training (momentum-free running averages).
  weights.ignore(prefix + ".num_batches_tracked");
  return {.weight = weights.take(prefix + ".weight", {channels}),
          .bias = weights.take(prefix + ".bias", {channels}),
          .running_mean = weights.take(prefix + ".running_mean", {channels}),
          .running_var = weights.take(prefix + ".running_var", {channels})};
}

}  // namespace

at::Tensor BatchNorm2d::operator()(const at::Tensor& x) const {
  return at::batch_norm(x, weight, bias, running_mean, running_var, /*training=*/false, /*momentum=*/0.0, eps,
                        /*cudnn_enabled=*/true);
}

at::Tensor VitPoseSimpleDecoder::operator()(const at::Tensor& features) const {
  // Upsampling by factor (not to a size), as torch's nn.Upsample(scale_factor) does: the factor also sets
  // the sampling positions.
  const std::vector<double> factors{scale_factor, scale_factor};
  return conv(at::upsample_bilinear2d(at::relu(features), c10::nullopt, /*align_corners=*/false, factors));
}

namespace {

// libtorch 1.13's CPU conv_transpose2d rejects bfloat16 (oneDNN takes it for a forward convolution and refuses
// the weight), so a bfloat16 model deconvolves in float32 and rounds the result back.
at::Tensor deconvolve(const at::Tensor& x, const at::Tensor& weight) {
  if (x.is_cpu() && x.scalar_type() == at::kBFloat16)
    return at::conv_transpose2d(x.to(at::kFloat), weight.to(at::kFloat), {}, 2, 1).to(at::kBFloat16);
  return at::conv_transpose2d(x, weight, {}, 2, 1);
}

}  // namespace

at::Tensor VitPoseClassicDecoder::operator()(const at::Tensor& features) const {
  const at::Tensor h = at::relu(batchnorm1(deconvolve(features, deconv1)));
  return conv(at::relu(batchnorm2(deconvolve(h, deconv2))));
}

VitPoseForPoseEstimation::VitPoseForPoseEstimation(VitPoseConfig config, VitPoseBackbone backbone, Head head)
    : config_(config), backbone_(std::move(backbone)), head_(std::move(head)) {}

at::Tensor VitPoseForPoseEstimation::heatmaps(const at::Tensor& pixel_values,
                                              std::optional<std::int64_t> dataset_index) const {
  const at::Tensor features = backbone_.feature_map(pixel_values, dataset_index);
  return std::visit([&](const auto& head) { return head(features); }, head_);
}

VitPoseForPoseEstimation load_vitpose_weights(Weights& weights, const VitPoseConfig& config) {
  VitPoseBackbone backbone = load_vitpose_backbone(weights, "backbone.", config.backbone);
  const std::int64_t d = config.backbone.hidden_size;
  VitPoseForPoseEstimation::Head head;
  if (config.use_simple_decoder) {
    head = VitPoseSimpleDecoder{.conv = load_conv2d(weights, "head.conv", d, config.num_labels, 3, 1, 1),
                                .scale_factor = config.scale_factor};
  } else {
    head = VitPoseClassicDecoder{
        .deconv1 = weights.take("head.deconv1.weight", {d, kClassicChannels, 4, 4}),
        .deconv2 = weights.take("head.deconv2.weight", {kClassicChannels, kClassicChannels, 4, 4}),
        .batchnorm1 = load_batch_norm(weights, "head.batchnorm1", kClassicChannels),
        .batchnorm2 = load_batch_norm(weights, "head.batchnorm2", kClassicChannels),
        .conv = load_conv2d(weights, "head.conv", kClassicChannels, config.num_labels, 1)};
  }
  return VitPoseForPoseEstimation(config, std::move(backbone), std::move(head));
}

VitPoseForPoseEstimation load_vitpose(const std::filesystem::path& dir, at::ScalarType dtype, at::Device device) {
  return load_model_folder(dir, "vitpose", dtype, device, [](const JsonConfig& json, Weights& weights) {
    return load_vitpose_weights(weights, vitpose_config_from_json(json));
  });
}

}  // namespace genzi::nn
