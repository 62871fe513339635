#include "genzi/pose2d/estimator_loader.h"

#include <c10/core/ScalarType.h>
#include <fmt/format.h>

#include <memory>
#include <utility>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/nn/vitpose.h"
#include "genzi/pose2d/heatmap_top_down_estimator.h"
#include "genzi/pose2d/onnx_top_down.h"

namespace genzi::pose2d {
namespace {

namespace fs = std::filesystem;

bool names_vitpose(const fs::path& folder) {
  const fs::path config_file = folder / "config.json";
  if (!fs::is_regular_file(config_file)) return false;
  nlohmann::json config;
  try {
    config = nlohmann::json::parse(read_file(config_file));
  } catch (const nlohmann::json::exception& e) {
    throw Error("not valid JSON", {.file = config_file.string(), .value = e.what()});
  }
  const auto architectures = config.find("architectures");
  if (architectures == config.end() || !architectures->is_array()) return false;
  for (const nlohmann::json& name : *architectures) {
    if (name.is_string() && name.get<std::string>() == "VitPoseForPoseEstimation") return true;
  }
  return false;
}

// The HeatmapTopDownEstimator around a loaded ViTPose, keeping the model alive and adding what was loaded to
// describe().
class VitPoseEstimator : public Estimator {
 public:
  VitPoseEstimator(const fs::path& folder, const EstimatorOptions& options) : folder_(folder), options_(options) {
    model_ = std::make_shared<const nn::VitPoseForPoseEstimation>(nn::load_vitpose(folder, options.dtype, options.device));
    const nn::VitPoseConfig& config = model_->config();
    mixture_of_experts_ = config.backbone.mixture_of_experts();
    if (mixture_of_experts_) {
      dataset_index_ = options.dataset_index.value_or(0);
      require(*dataset_index_ >= 0 && *dataset_index_ < config.backbone.num_experts, "dataset index out of range",
              {.file = folder.string(), .field = "dataset_index", .value = std::to_string(*dataset_index_),
               .expected = fmt::format("0 to {} (the model's {} experts; 0 is COCO)", config.backbone.num_experts - 1,
                                       config.backbone.num_experts)});
    }

    VitPoseProcessingConfig processing = read_vitpose_processing_config(folder);
    const fs::path processor_file = folder / "preprocessor_config.json";
    if (!fs::exists(processor_file)) {  // the processor's default size is ViTPose-B's; the model states its own
      processing.width = int(config.backbone.image_width);
      processing.height = int(config.backbone.image_height);
    }
    require(processing.width == config.backbone.image_width && processing.height == config.backbone.image_height,
            "the processor's input size differs from the model's image_size",
            {.file = processor_file.string(), .field = "size", .value = fmt::format("{}x{}", processing.width, processing.height),
             .expected = fmt::format("{}x{} (width x height, config.json backbone_config.image_size)",
                                     config.backbone.image_width, config.backbone.image_height)});

    const std::string name = folder.string();
    const std::string layout =
        options.layout.empty() ? layout_for_keypoint_count(int(config.num_labels), name) : options.layout;
    const std::shared_ptr<const nn::VitPoseForPoseEstimation> model = model_;
    const std::optional<std::int64_t> index = dataset_index_;
    const at::ScalarType dtype = options.dtype;
    const at::Device device = options.device;
    HeatmapNetwork network = [model, index, dtype, device](const at::Tensor& pixel_values) {
      return model->heatmaps(pixel_values.to(device, dtype), index);
    };
    inner_ = std::make_unique<HeatmapTopDownEstimator>(std::move(network), processing, layout, name);
  }

  PoseDetection estimate(const Image8& image, const std::array<double, 4>& box_xyxy) override {
    return inner_->estimate(image, box_xyxy);
  }
  std::string layout() const override { return inner_->layout(); }
  nlohmann::json describe() const override {
    nlohmann::json description = inner_->describe();
    description["folder"] = folder_.string();
    description["architecture"] = mixture_of_experts_ ? "ViTPose+" : "ViTPose";
    description["dtype"] = std::string(c10::toString(options_.dtype));
    description["device"] = options_.device.str();
    description["dataset_index"] = dataset_index_ ? nlohmann::json(*dataset_index_) : nlohmann::json(nullptr);
    if (mixture_of_experts_) description["experts"] = model_->config().backbone.num_experts;
    return description;
  }

 private:
  fs::path folder_;
  EstimatorOptions options_;
  std::shared_ptr<const nn::VitPoseForPoseEstimation> model_;
  bool mixture_of_experts_ = false;
  std::optional<std::int64_t> dataset_index_;
  std::unique_ptr<HeatmapTopDownEstimator> inner_;
};

}  // namespace

std::unique_ptr<Estimator> load_estimator(const fs::path& path, const EstimatorOptions& options) {
  if (path.extension() == ".onnx") {
    OnnxTopDownConfig config;
    config.input_width = options.onnx_input_width;
    config.input_height = options.onnx_input_height;
    config.simcc_score = options.simcc_score;
    config.layout = options.layout;
    return std::make_unique<OnnxTopDownEstimator>(path, config);
  }
  const ErrorContext expected{.file = path.string(),
                              .expected = "a ViTPose / ViTPose+ folder (config.json naming VitPoseForPoseEstimation, "
                                          "model.safetensors) or a top-down .onnx file"};
  require(fs::exists(path), "the pose model does not exist", expected);
  require(fs::is_directory(path) && names_vitpose(path), "not a pose model genzi can run", expected);
  return std::make_unique<VitPoseEstimator>(path, options);
}

}  // namespace genzi::pose2d
