#include "genzi/pose2d/onnx_top_down.h"

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "genzi/body/keypoint_tables.h"
#include "genzi/core/error.h"

namespace genzi::pose2d {

struct OnnxTopDownEstimator::Net {
  cv::dnn::Net net;
  std::vector<std::string> output_names;
};

namespace {

std::string shape_text(const std::vector<int>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

}  // namespace

OnnxTopDownEstimator::OnnxTopDownEstimator(std::filesystem::path onnx_file, OnnxTopDownConfig config)
    : file_(std::move(onnx_file)), config_(std::move(config)), net_(std::make_unique<Net>()) {
  require(std::filesystem::exists(file_), "the ONNX pose model does not exist", {.file = file_.string()});
  require(config_.input_width > 0 && config_.input_height > 0, "the network input size must be positive",
          {.file = file_.string(), .field = "input size"});
  try {
    net_->net = cv::dnn::readNetFromONNX(file_.string());
  } catch (const cv::Exception& e) {
    throw Error("OpenCV's dnn module (OpenCV " CV_VERSION ") cannot read this ONNX graph",
                {.file = file_.string(), .value = e.what()});
  }
  require(!net_->net.empty(), "OpenCV's dnn module read an empty network from this ONNX file", {.file = file_.string()});
  net_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  net_->output_names = net_->net.getUnconnectedOutLayersNames();

  // A trial run settles what the outputs are, and fails here rather than on the first image.
  const auto outputs = run(std::vector<float>(std::size_t(3) * config_.input_width * config_.input_height, 0.0f));
  auto is_simcc = [](const OnnxOutput& o) { return o.shape.size() == 3 && o.shape[0] == 1; };
  if (outputs.size() == 2 && is_simcc(outputs[0]) && is_simcc(outputs[1]) && outputs[0].shape[1] == outputs[1].shape[1]) {
    simcc_ = true;
    num_keypoints_ = outputs[0].shape[1];
    const auto expected_x = int(std::lround(config_.input_width * config_.simcc_split_ratio));
    if (outputs[1].name.find("simcc_x") != std::string::npos) {
      x_output_ = 1;
    } else if (outputs[0].name.find("simcc_x") == std::string::npos && outputs[1].shape[2] == expected_x &&
               outputs[0].shape[2] != expected_x) {
      x_output_ = 1;
    }
    const auto expected_y = int(std::lround(config_.input_height * config_.simcc_split_ratio));
    require(outputs[x_output_].shape[2] == expected_x && outputs[1 - x_output_].shape[2] == expected_y,
            "the SimCC output lengths do not match the stated input size and split ratio",
            {.file = file_.string(), .field = "simcc_x, simcc_y",
             .value = shape_text(outputs[x_output_].shape) + ", " + shape_text(outputs[1 - x_output_].shape),
             .expected = "[1, K, " + std::to_string(expected_x) + "], [1, K, " + std::to_string(expected_y) + "]"});
  } else if (outputs.size() == 1 && outputs[0].shape.size() == 4 && outputs[0].shape[0] == 1) {
    num_keypoints_ = outputs[0].shape[1];
  } else {
    std::string found;
    for (const auto& o : outputs) found += (found.empty() ? "" : ", ") + o.name + " " + shape_text(o.shape);
    throw Error("the ONNX pose model's outputs are neither SimCC nor heatmaps",
                {.file = file_.string(), .field = "outputs", .value = found,
                 .expected = "simcc_x [1, K, W*r] and simcc_y [1, K, H*r], or heatmaps [1, K, h, w]"});
  }
  layout_ = config_.layout.empty() ? layout_for_keypoint_count(num_keypoints_, file_.string()) : config_.layout;
  const auto count = int(body::keypoint_layout(layout_).keypoints.size());
  require(count == num_keypoints_, "the model's keypoint count does not match the declared layout",
          {.file = file_.string(), .field = "layout", .value = std::to_string(num_keypoints_),
           .expected = std::to_string(count) + " (" + layout_ + ")"});
}

OnnxTopDownEstimator::~OnnxTopDownEstimator() = default;

std::vector<OnnxOutput> OnnxTopDownEstimator::run(const std::vector<float>& input) const {
  const int h = config_.input_height, w = config_.input_width;
  require(input.size() == std::size_t(3) * h * w, "the network input has the wrong size",
          {.file = file_.string(), .field = "input", .value = std::to_string(input.size()),
           .expected = "3 x " + std::to_string(h) + " x " + std::to_string(w)});
  const int dims[4] = {1, 3, h, w};
  cv::Mat blob(4, dims, CV_32F, const_cast<float*>(input.data()));
  std::vector<cv::Mat> mats;
  try {
    net_->net.setInput(blob);
    net_->net.forward(mats, net_->output_names);
  } catch (const cv::Exception& e) {
    throw Error("OpenCV's dnn module (OpenCV " CV_VERSION ") cannot run this ONNX graph",
                {.file = file_.string(), .value = e.what(),
                 .expected = "operators OpenCV supports, on an input [1, 3, " + std::to_string(h) + ", " +
                             std::to_string(w) + "] (the stated input size)"});
  }
  std::vector<OnnxOutput> outputs;
  for (std::size_t i = 0; i < mats.size(); ++i) {
    OnnxOutput out;
    out.name = i < net_->output_names.size() ? net_->output_names[i] : std::to_string(i);
    for (int d = 0; d < mats[i].dims; ++d) out.shape.push_back(mats[i].size[d]);
    const cv::Mat values = mats[i].isContinuous() ? mats[i] : mats[i].clone();
    require(values.type() == CV_32F, "the ONNX pose model's output is not float32", {.file = file_.string(), .field = out.name});
    out.values.assign(values.ptr<float>(), values.ptr<float>() + values.total());
    outputs.push_back(std::move(out));
  }
  return outputs;
}

std::vector<float> OnnxTopDownEstimator::input_for(const Image8& image, const TopDownCrop& crop) const {
  require(image.channels == 3 && !image.empty(), "the pose model expects an RGB image",
          {.file = file_.string(), .field = "image", .value = std::to_string(image.channels) + " channels"});
  const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  const cv::Mat matrix = (cv::Mat_<double>(2, 3) << crop.matrix[0], crop.matrix[1], crop.matrix[2], crop.matrix[3],
                          crop.matrix[4], crop.matrix[5]);
  cv::Mat warped;
  cv::warpAffine(src, warped, matrix, cv::Size(crop.input_width, crop.input_height), cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const std::size_t plane = std::size_t(crop.input_width) * crop.input_height;
  std::vector<float> input(3 * plane);
  for (int y = 0; y < crop.input_height; ++y) {
    const std::uint8_t* row = warped.ptr<std::uint8_t>(y);
    for (int x = 0; x < crop.input_width; ++x) {
      for (int c = 0; c < 3; ++c) {
        input[c * plane + std::size_t(y) * crop.input_width + x] =
            float((double(row[x * 3 + c]) - config_.mean[c]) / config_.std[c]);
      }
    }
  }
  return input;
}

PoseDetection OnnxTopDownEstimator::estimate(const Image8& image, const std::array<double, 4>& box_xyxy) {
  const TopDownCrop crop = mmpose_top_down_crop(box_xyxy, config_.input_width, config_.input_height, config_.padding);
  const auto outputs = run(input_for(image, crop));
  PoseDetection detection{layout_, {}, box_xyxy};
  if (simcc_) {
    detection.keypoints = decode_simcc(outputs[x_output_].values, outputs[1 - x_output_].values, num_keypoints_,
                                       config_.simcc_split_ratio, config_.simcc_score, crop);
  } else {
    detection.keypoints = decode_heatmaps(outputs[0].values, num_keypoints_, outputs[0].shape[2], outputs[0].shape[3], crop);
  }
  return detection;
}

nlohmann::json OnnxTopDownEstimator::describe() const {
  nlohmann::json decode = simcc_ ? nlohmann::json{{"kind", "simcc"},
                                                  {"split_ratio", config_.simcc_split_ratio},
                                                  {"score", simcc_score_name(config_.simcc_score)}}
                                 : nlohmann::json{{"kind", "heatmap"}};
  return {{"backend", "onnx_top_down (OpenCV dnn " CV_VERSION ")"},
          {"model", file_.string()},
          {"layout", layout_},
          {"input", {{"width", config_.input_width}, {"height", config_.input_height}}},
          {"mean", config_.mean},
          {"std", config_.std},
          {"padding", config_.padding},
          {"decode", decode}};
}

}  // namespace genzi::pose2d
