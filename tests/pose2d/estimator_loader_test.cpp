#include "genzi/pose2d/estimator_loader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <memory>

#include "genzi/core/error.h"
#include "genzi/nn/vitpose.h"
#include "genzi/pose2d/heatmap_top_down_estimator.h"
#include "genzi/pose2d/onnx_top_down.h"
#include "pose2d_test_models.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::pose2d {
namespace {

namespace fs = std::filesystem;

Image8 test_image() {
  Image8 image(120, 160, 3);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::uint8_t((i * 37 + i / 97) % 256);
  return image;
}

const std::array<double, 4> kBox{20, 25, 95, 150};

void expect_same_keypoints(const PoseDetection& actual, const PoseDetection& expected) {
  EXPECT_EQ(actual.layout, expected.layout);
  EXPECT_EQ(actual.box, expected.box);
  ASSERT_EQ(actual.keypoints.size(), expected.keypoints.size());
  for (std::size_t i = 0; i < actual.keypoints.size(); ++i) {
    EXPECT_DOUBLE_EQ(actual.keypoints[i].x, expected.keypoints[i].x) << i;
    EXPECT_DOUBLE_EQ(actual.keypoints[i].y, expected.keypoints[i].y) << i;
    EXPECT_DOUBLE_EQ(actual.keypoints[i].score, expected.keypoints[i].score) << i;
  }
}

TEST(EstimatorLoader, VitPoseFolderRunsTheModelWithItsProcessor) {
  const fs::path folder = test::vitpose_models_dir() / "plain";
  const std::unique_ptr<Estimator> estimator = load_estimator(folder);
  EXPECT_EQ(estimator->layout(), "coco17");

  const nn::VitPoseForPoseEstimation model = nn::load_vitpose(folder);
  const VitPoseProcessingConfig processing = read_vitpose_processing_config(folder);
  ASSERT_EQ(processing.width, 48);  // from preprocessor_config.json
  HeatmapTopDownEstimator direct([&](const at::Tensor& pixels) { return model.heatmaps(pixels); }, processing,
                                 "coco17", folder.string());
  const Image8 image = test_image();
  const PoseDetection detection = estimator->estimate(image, kBox);
  expect_same_keypoints(detection, direct.estimate(image, kBox));
  // Random weights still give distinct keypoints inside the padded box.
  EXPECT_NE(detection.keypoints[0].x, detection.keypoints[1].x);

  const nlohmann::json description = estimator->describe();
  EXPECT_EQ(description.at("folder"), folder.string());
  EXPECT_EQ(description.at("architecture"), "ViTPose");
  EXPECT_EQ(description.at("dtype"), "Float");
  EXPECT_EQ(description.at("device"), "cpu");
  EXPECT_TRUE(description.at("dataset_index").is_null());
  EXPECT_EQ(description.at("input").at("height"), 64);
}

TEST(EstimatorLoader, MixtureOfExpertsDefaultsToTheCocoExpert) {
  const fs::path folder = test::vitpose_models_dir() / "moe";
  const std::unique_ptr<Estimator> by_default = load_estimator(folder);
  const nlohmann::json description = by_default->describe();
  EXPECT_EQ(description.at("architecture"), "ViTPose+");
  EXPECT_EQ(description.at("dataset_index"), 0);
  EXPECT_EQ(description.at("experts"), 2);
  // No preprocessor_config.json: the input size is the model's image_size, not the processor's 192x256.
  EXPECT_EQ(description.at("input").at("width"), 48);

  const nn::VitPoseForPoseEstimation model = nn::load_vitpose(folder);
  VitPoseProcessingConfig processing;
  processing.width = 48;
  processing.height = 64;
  const Image8 image = test_image();
  for (std::int64_t index : {0, 1}) {
    HeatmapTopDownEstimator direct([&](const at::Tensor& pixels) { return model.heatmaps(pixels, index); }, processing,
                                   "coco17");
    EstimatorOptions options;
    options.dataset_index = index;
    expect_same_keypoints(load_estimator(folder, options)->estimate(image, kBox), direct.estimate(image, kBox));
    if (index == 0) expect_same_keypoints(by_default->estimate(image, kBox), direct.estimate(image, kBox));
  }
  EstimatorOptions out_of_range;
  out_of_range.dataset_index = 2;
  test::expect_error([&] { load_estimator(folder, out_of_range); }, {folder.string(), "dataset_index", "0 to 1"});
}

TEST(EstimatorLoader, ForcedLayoutAndDtype) {
  EstimatorOptions options;
  options.layout = "halpe26";
  options.dtype = at::kBFloat16;
  const std::unique_ptr<Estimator> estimator = load_estimator(test::vitpose_models_dir() / "plain", options);
  EXPECT_EQ(estimator->layout(), "halpe26");
  EXPECT_EQ(estimator->describe().at("dtype"), "BFloat16");
  // The network gives 17 heatmaps, which the forced layout does not have.
  test::expect_error([&] { estimator->estimate(test_image(), kBox); }, {"17"});
}

TEST(EstimatorLoader, OnnxFileRunsThroughOpenCv) {
  const fs::path file = test::onnx_models_dir() / "simcc.onnx";
  EstimatorOptions options;
  options.onnx_input_width = 48;
  options.onnx_input_height = 64;
  const std::unique_ptr<Estimator> estimator = load_estimator(file, options);
  EXPECT_EQ(estimator->layout(), "coco17");
  OnnxTopDownConfig config;
  config.input_width = 48;
  config.input_height = 64;
  OnnxTopDownEstimator direct(file, config);
  const Image8 image = test_image();
  expect_same_keypoints(estimator->estimate(image, kBox), direct.estimate(image, kBox));
  EXPECT_EQ(estimator->describe().at("input").at("width"), 48);
  EXPECT_EQ(estimator->describe().at("decode").at("score"), "min");

  options.simcc_score = SimccScore::kMean;
  config.simcc_score = SimccScore::kMean;
  const PoseDetection mean = load_estimator(file, options)->estimate(image, kBox);
  expect_same_keypoints(mean, OnnxTopDownEstimator(file, config).estimate(image, kBox));
  const PoseDetection min = estimator->estimate(image, kBox);
  for (std::size_t i = 0; i < min.keypoints.size(); ++i) {
    EXPECT_GE(mean.keypoints[i].score, min.keypoints[i].score) << i;
    // The same argmax; only a keypoint that mmpose marks invalid (score <= 0) moves.
    if (min.keypoints[i].score > 0) {
      EXPECT_DOUBLE_EQ(mean.keypoints[i].x, min.keypoints[i].x) << i;
    }
  }
}

TEST(EstimatorLoader, SimccScoreRuleIsMinOrMean) {
  EXPECT_EQ(parse_simcc_score("min", "f"), SimccScore::kMin);
  EXPECT_EQ(parse_simcc_score("mean", "f"), SimccScore::kMean);
  EXPECT_EQ(simcc_score_name(SimccScore::kMean), "mean");
  test::expect_error([] { parse_simcc_score("max", "pose2d.simcc_score"); }, {"pose2d.simcc_score", "max", "min", "mean"});
}

TEST(EstimatorLoader, AnythingElseNamesThePathAndWhatWasExpected) {
  const fs::path dir = test::scratch_dir("pose2d_loader_bad");
  test::expect_error([&] { load_estimator(dir / "missing"); }, {(dir / "missing").string(), "does not exist", ".onnx"});
  test::expect_error([&] { load_estimator(dir); }, {dir.string(), "VitPoseForPoseEstimation", ".onnx"});
  std::ofstream(dir / "config.json") << R"({"architectures": ["CLIPModel"]})";
  test::expect_error([&] { load_estimator(dir); }, {dir.string(), "not a pose model"});
  std::ofstream(dir / "weights.pth") << "x";
  test::expect_error([&] { load_estimator(dir / "weights.pth"); }, {"weights.pth", "not a pose model"});
  EXPECT_THROW(load_estimator(dir / "missing.onnx"), Error);
}

}  // namespace
}  // namespace genzi::pose2d
