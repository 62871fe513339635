// One genzi ViTPose forward (src/genzi/nn/vitpose.h), timed: the genzi side of bench/pose2d, measured exactly as
// transformers_vitpose_bench.py measures VitPoseForPoseEstimation and printed as the same JSON line.
//
//   genzi_vitpose_bench --model DIR [--batch B] [--threads N] [--repeats R] [--warmup W] [--dtype fp32|bf16]
//                       [--dataset-index I] [--seed S] [--save-heatmaps FILE]
//
// pixel_values are at::manual_seed(S); at::randn({B, 3, H, W}) in float32 (the same numbers as torch.randn in
// Python), then cast to the dtype; dataset_index is passed to ViTPose+ models only, as on the Python side.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <c10/core/GradMode.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "genzi/core/runtime.h"
#include "genzi/core/tensor_io.h"
#include "genzi/nn/vitpose.h"
#include "process_usage.h"

namespace {

namespace fs = std::filesystem;

struct Options {
  fs::path model;
  std::int64_t batch = 1;
  int threads = 2;
  int repeats = 3;
  int warmup = 1;
  std::string dtype = "fp32";
  std::int64_t dataset_index = 0;
  std::uint64_t seed = 0;
  fs::path save_heatmaps;
};

constexpr const char* kUsage =
    "usage: genzi_vitpose_bench --model DIR [--batch B] [--threads N] [--repeats R] [--warmup W] "
    "[--dtype fp32|bf16] [--dataset-index I] [--seed S] [--save-heatmaps FILE]";

// nullopt (after saying why) when the command line is not understood.
std::optional<Options> parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      std::cout << kUsage << "\n";
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::cerr << "genzi_vitpose_bench: " << flag << " needs a value\n" << kUsage << "\n";
      return std::nullopt;
    }
    const std::string value = argv[++i];
    try {
      if (flag == "--model") options.model = value;
      else if (flag == "--batch") options.batch = std::stoll(value);
      else if (flag == "--threads") options.threads = std::stoi(value);
      else if (flag == "--repeats") options.repeats = std::stoi(value);
      else if (flag == "--warmup") options.warmup = std::stoi(value);
      else if (flag == "--dtype") options.dtype = value;
      else if (flag == "--dataset-index") options.dataset_index = std::stoll(value);
      else if (flag == "--seed") options.seed = std::stoull(value);
      else if (flag == "--save-heatmaps") options.save_heatmaps = value;
      else {
        std::cerr << "genzi_vitpose_bench: unknown flag " << flag << "\n" << kUsage << "\n";
        return std::nullopt;
      }
    } catch (const std::exception&) {
      std::cerr << "genzi_vitpose_bench: " << flag << " " << value << " is not a number\n";
      return std::nullopt;
    }
  }
  if (options.model.empty() || options.batch < 1 || options.threads < 1 || options.repeats < 0 ||
      options.warmup < 0 || (options.dtype != "fp32" && options.dtype != "bf16")) {
    std::cerr << "genzi_vitpose_bench: need --model, batch and threads >= 1, repeats and warmup >= 0, "
                 "dtype fp32 or bf16\n"
              << kUsage << "\n";
    return std::nullopt;
  }
  return options;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Rounded as the Python side rounds, so the two JSON lines read alike.
double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(value * scale) / scale;
}

}  // namespace

int main(int argc, char** argv) {
  genzi::runtime::ensure_startup_environment(argc, argv);
  const std::optional<Options> parsed = parse(argc, argv);
  if (!parsed) return 2;
  const Options& options = *parsed;
  genzi::runtime::configure_threads(options.threads);
  const at::ScalarType dtype = options.dtype == "bf16" ? at::kBFloat16 : at::kFloat;

  try {
    c10::NoGradGuard no_grad;
    auto started = std::chrono::steady_clock::now();
    const genzi::nn::VitPoseForPoseEstimation model = genzi::nn::load_vitpose(options.model, dtype);
    const double load_s = seconds_since(started);
    const double rss_load = genzi::bench::peak_rss_mib();

    const genzi::nn::VitPoseBackboneConfig& backbone = model.config().backbone;
    at::manual_seed(options.seed);
    const at::Tensor pixels =
        at::randn({options.batch, backbone.num_channels, backbone.image_height, backbone.image_width}).to(dtype);
    const std::optional<std::int64_t> dataset_index =
        backbone.mixture_of_experts() ? std::optional<std::int64_t>(options.dataset_index) : std::nullopt;

    std::vector<double> warmup_times, times;
    double cpu_started = 0;
    at::Tensor heatmaps;
    for (int call = 0; call < options.warmup + options.repeats; ++call) {
      if (call == options.warmup) cpu_started = genzi::bench::process_cpu_seconds();
      started = std::chrono::steady_clock::now();
      heatmaps = model.heatmaps(pixels, dataset_index);
      (call >= options.warmup ? times : warmup_times).push_back(seconds_since(started));
    }
    const double cpu_per_call =
        times.empty() ? 0.0 : (genzi::bench::process_cpu_seconds() - cpu_started) / static_cast<double>(times.size());
    if (!heatmaps.defined()) heatmaps = model.heatmaps(pixels, dataset_index);  // --warmup 0 --repeats 0
    if (!options.save_heatmaps.empty()) {
      genzi::save_safetensors(options.save_heatmaps, {{"heatmaps", heatmaps.to(at::kFloat).contiguous()}});
    }

    const auto rounded_all = [](const std::vector<double>& values) {
      std::vector<double> out;
      for (double v : values) out.push_back(rounded(v, 5));
      return out;
    };
    nlohmann::ordered_json line = {
        {"side", "genzi"},
        {"model", options.model.filename().string()},
        {"batch", options.batch},
        {"threads", at::get_num_threads()},
        {"dtype", options.dtype},
        {"dataset_index", dataset_index ? nlohmann::ordered_json(*dataset_index) : nlohmann::ordered_json(nullptr)},
        {"seed", options.seed},
        {"load_s", rounded(load_s, 4)},
        {"median_s", times.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(rounded(median(times), 5))},
        {"times_s", rounded_all(times)},
        {"warmup_s", rounded_all(warmup_times)},
        {"cpu_s_per_call", times.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(rounded(cpu_per_call, 5))},
        {"rss_load_mib", rounded(rss_load, 1)},
        {"peak_rss_mib", rounded(genzi::bench::peak_rss_mib(), 1)},
        {"heatmaps_shape", heatmaps.sizes().vec()},
        {"heatmaps_abs_mean", heatmaps.to(at::kFloat).abs().mean().item<double>()},
    };
    std::cout << line.dump() << std::endl;
  } catch (const std::exception& error) {
    std::cerr << "genzi_vitpose_bench: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
