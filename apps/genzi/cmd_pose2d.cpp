// genzi pose2d: the 2D keypoints of one person in one image, from a ViTPose / ViTPose+ folder (or a Hugging Face
// repo id of one in the local cache, nn/hf_cache.h) or a top-down ONNX model (pose2d/estimator_loader.h), for a box
// given as --box, as the bounding box of --mask, or the whole image.
//
// --out kp.json     keypoints.json (lift/keypoints.h: the layout, hypothesis 0 with view 0), readable by
//                   `genzi fit --keypoints`, plus a "pose2d" member with the image, the box, where it came from
//                   and the model's description (the reader ignores members it does not know); negative
//                   scores (a heatmap maximum below 0) are written as 0, which keypoints.json requires
// --overlay O.png   the image with the keypoints as dots coloured red (score 0) to green (score >= 1); points
//                   under the 0.25 acceptance score drawn faint (body/keypoint_tables.h has no skeleton edges)
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "genzi/body/keypoint_tables.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/image.h"
#include "genzi/core/log.h"
#include "genzi/lift/keypoints.h"
#include "genzi/nn/hf_cache.h"
#include "genzi/pose2d/estimator_loader.h"
#include "genzi/pose2d/person_box.h"
#include "nn_flags.h"

namespace {

namespace fs = std::filesystem;

constexpr double kScoreThreshold = 0.25;  // the reference's view acceptance score (lift::AcceptanceRule)

struct Pose2dArgs {
  std::string model;
  std::string image_file;
  std::string box_text;
  std::string mask_file;
  std::string out_file;
  std::string overlay_file;
  std::optional<std::int64_t> dataset_index;
  std::string input_size;
  std::string simcc_score = "min";
  std::string layout;
  genzi::cli::ModelFlags flags;
};

// "x0,y0,x1,y1" (pixels, x0 < x1, y0 < y1).
std::array<double, 4> parse_box(const std::string& text) {
  const genzi::ErrorContext context{.field = "--box", .value = text, .expected = "x0,y0,x1,y1 pixels with x0 < x1 and y0 < y1"};
  std::array<double, 4> box{};
  std::istringstream in(text);
  for (int i = 0; i < 4; ++i) {
    if (i > 0) {
      char comma = 0;
      genzi::require(bool(in >> comma) && comma == ',', "the box needs four comma-separated numbers", context);
    }
    genzi::require(bool(in >> box[i]), "the box needs four comma-separated numbers", context);
  }
  in >> std::ws;
  genzi::require(in.eof(), "the box needs four comma-separated numbers", context);
  genzi::require(box[0] < box[2] && box[1] < box[3], "the box is empty", context);
  return box;
}

// "WxH" (positive integers).
std::array<int, 2> parse_size(const std::string& text) {
  const genzi::ErrorContext context{.field = "--input-size", .value = text, .expected = "WIDTHxHEIGHT, e.g. 192x256"};
  std::istringstream in(text);
  int width = 0, height = 0;
  char x = 0;
  genzi::require(bool(in >> width) && bool(in >> x) && (x == 'x' || x == 'X') && bool(in >> height), "not a size", context);
  in >> std::ws;
  genzi::require(in.eof() && width > 0 && height > 0, "not a size", context);
  return {width, height};
}

genzi::Image8 to_rgb(const genzi::Image8& image) {
  if (image.channels == 3) return image;
  genzi::Image8 rgb(image.width, image.height, 3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = image.at(x, y, image.channels >= 3 ? c : 0);
    }
  }
  return rgb;
}

cv::Scalar score_colour(double score) {  // RGB, red at 0 to green at >= 1
  const double t = std::clamp(score, 0.0, 1.0);
  return {255 * (1 - t), 255 * t, 0};
}

genzi::Image8 draw_keypoints(const genzi::Image8& rgb, const std::vector<genzi::lift::Keypoint2d>& keypoints,
                             const std::array<double, 4>& box) {
  cv::Mat canvas = cv::Mat(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data())).clone();
  const int radius = std::max(2, std::min(rgb.width, rgb.height) / 120);
  cv::rectangle(canvas, cv::Point(int(box[0]), int(box[1])), cv::Point(int(box[2]) - 1, int(box[3]) - 1),
                cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  const auto draw = [&](cv::Mat& target, bool confident) {
    for (const genzi::lift::Keypoint2d& k : keypoints) {
      if ((k.score >= kScoreThreshold) != confident) continue;
      const cv::Point centre(int(std::lround(k.x)), int(std::lround(k.y)));
      cv::circle(target, centre, radius, score_colour(k.score), cv::FILLED, cv::LINE_AA);
      cv::circle(target, centre, radius, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  };
  cv::Mat faint = canvas.clone();
  draw(faint, false);
  cv::addWeighted(faint, 0.35, canvas, 0.65, 0, canvas);
  draw(canvas, true);
  genzi::Image8 out(rgb.width, rgb.height, 3);
  std::copy(canvas.data, canvas.data + out.data.size(), out.data.begin());
  return out;
}

void run_pose2d(const Pose2dArgs& args) {
  using namespace genzi;
  require(args.box_text.empty() || args.mask_file.empty(), "give at most one of --box and --mask",
          {.field = "--box", .expected = "--box x0,y0,x1,y1, --mask FILE, or neither (the whole image)"});
  const nn::ModelLocation model = nn::locate_model(args.model, "--model");
  const bool onnx = model.path.extension() == ".onnx";
  pose2d::EstimatorOptions options;
  options.dtype = cli::model_dtype(args.flags);
  options.device = cli::model_device(args.flags);
  options.dataset_index = args.dataset_index;
  if (!args.layout.empty()) {
    const auto layouts = body::keypoint_layouts();
    require(std::any_of(layouts.begin(), layouts.end(), [&](const body::KeypointLayout& l) { return l.name == args.layout; }),
            "unknown keypoint layout",
            {.field = "--layout", .value = args.layout, .expected = "coco17, halpe26, halpe68 or coco_wholebody133"});
    options.layout = args.layout;
  }
  if (onnx) {
    require(options.device.is_cpu() && options.dtype == at::kFloat, "ONNX models run in float32 on the CPU (OpenCV dnn)",
            {.field = "--device", .value = args.flags.device + " " + args.flags.dtype, .expected = "cpu fp32 with an .onnx --model"});
    if (!args.input_size.empty()) {
      const auto size = parse_size(args.input_size);
      options.onnx_input_width = size[0];
      options.onnx_input_height = size[1];
    }
    options.simcc_score = pose2d::parse_simcc_score(args.simcc_score, "--simcc-score");
  } else {
    require(args.input_size.empty(), "a ViTPose folder states its own input size",
            {.field = "--input-size", .value = args.input_size, .expected = "--input-size only with an .onnx --model"});
    require(args.simcc_score == "min", "a ViTPose folder gives heatmaps, not SimCC vectors",
            {.field = "--simcc-score", .value = args.simcc_score, .expected = "--simcc-score only with an .onnx --model"});
  }

  const Image8 image = to_rgb(read_image(args.image_file));
  std::array<double, 4> box{0, 0, double(image.width), double(image.height)};
  std::string box_from = "image";
  if (!args.box_text.empty()) {
    box = parse_box(args.box_text);
    box_from = "box";
    require(box[0] < image.width && box[1] < image.height && box[2] > 0 && box[3] > 0, "the box is outside the image",
            {.file = args.image_file, .field = "--box", .value = args.box_text,
             .expected = fmt::format("a box overlapping the {}x{} image", image.width, image.height)});
  } else if (!args.mask_file.empty()) {
    const Image8 mask = read_image(args.mask_file);
    require(mask.width == image.width && mask.height == image.height, "the mask and the image differ in size",
            {.file = args.mask_file, .field = "--mask", .value = fmt::format("{}x{}", mask.width, mask.height),
             .expected = fmt::format("{}x{} like {}", image.width, image.height, args.image_file)});
    box = pose2d::person_box_from_mask(mask, args.mask_file);
    box_from = "mask";
  }

  log::info(fmt::format("loading {} ({}, {})", model.path.string(), args.flags.dtype, args.flags.device));
  const std::unique_ptr<pose2d::Estimator> estimator = pose2d::load_estimator(model.path, options);
  const pose2d::PoseDetection detection = estimator->estimate(image, box);

  // keypoints.json holds scores >= 0: negative heatmap maxima become 0 (pose2d::view_keypoints), which means the
  // same to the fitting (no weight, not accepted).
  const auto clamped = std::count_if(detection.keypoints.begin(), detection.keypoints.end(),
                                     [](const lift::Keypoint2d& k) { return k.score < 0; });
  lift::KeypointFile file;
  file.layout = detection.layout;
  file.hypotheses.push_back({.id = 0, .views = {pose2d::view_keypoints(detection, 0)}});
  const fs::path out(args.out_file);
  // The format's own writer keeps the keypoints exactly as `genzi fit` reads them; the record joins them. The
  // first pass goes to a side file, so `out` never exists without its record.
  nlohmann::json description = estimator->describe();
  nn::record_cache_source(model, description);  // describe() names the snapshot folder, not the id
  const fs::path plain = out.string() + ".keypoints-only";
  write_keypoints_json(plain, file);
  nlohmann::json root = nlohmann::json::parse(read_file(plain));
  fs::remove(plain);
  root["pose2d"] = {{"image", args.image_file},
                    {"image_size", {image.width, image.height}},
                    {"box", detection.box},
                    {"box_from", box_from},
                    {"mask", args.mask_file.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.mask_file)},
                    {"negative_scores_set_to_0", clamped},
                    {"model", description}};
  write_file_atomically(out, root.dump(1) + "\n");

  if (!args.overlay_file.empty()) write_image(args.overlay_file, draw_keypoints(image, file.hypotheses[0].views[0].keypoints, detection.box));

  const auto confident = std::count_if(detection.keypoints.begin(), detection.keypoints.end(),
                                       [](const lift::Keypoint2d& k) { return k.score >= kScoreThreshold; });
  std::printf("%s: %d of %d keypoints with score >= %.2f in box [%.1f, %.1f, %.1f, %.1f] (%s) -> %s\n",
              detection.layout.c_str(), int(confident), int(detection.keypoints.size()), kScoreThreshold, box[0], box[1],
              box[2], box[3], box_from.c_str(), args.out_file.c_str());
}

}  // namespace

void add_pose2d_command(CLI::App& app) {
  auto args = std::make_shared<Pose2dArgs>();
  CLI::App* cmd = app.add_subcommand("pose2d", "2D keypoints of one person in an image (ViTPose folder or top-down ONNX)");
  cmd->add_option("--model", args->model,
                  "a ViTPose / ViTPose+ folder (transformers), a top-down .onnx file, or a Hugging Face repo id "
                  "(org/name[@revision]) of a ViTPose folder in the local cache")
      ->required();
  cmd->add_option("--image", args->image_file, "the image (PNG/JPEG)")->required();
  cmd->add_option("--box", args->box_text, "the person box x0,y0,x1,y1 in pixels (default: the whole image)");
  cmd->add_option("--mask", args->mask_file, "a mask whose nonzero pixels' bounding box is the person box");
  cmd->add_option("--out", args->out_file, "keypoints.json to write")->required();
  cmd->add_option("--overlay", args->overlay_file, "PNG of the image with the keypoints drawn");
  cmd->add_option("--dataset-index", args->dataset_index, "ViTPose+ expert (0 COCO, the default)");
  cmd->add_option("--input-size", args->input_size, "ONNX input WIDTHxHEIGHT (default 192x256)");
  cmd->add_option("--simcc-score", args->simcc_score,
                  "ONNX SimCC models: min of the x and y maxima (mmpose, the default) or mean (rtmlib, DWPose ports)");
  cmd->add_option("--layout", args->layout, "force the keypoint layout (default: from the keypoint count)");
  genzi::cli::add_model_flags(*cmd, args->flags);
  cmd->callback([args] { run_pose2d(*args); });
}
