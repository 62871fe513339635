// genzi's side of bench/nn: one Stable Diffusion measurement per process, the same calls, inputs and JSON line
// as bench/nn/diffusers_bench.py (see its docstring), plus `--what inpaint50`, one whole dynamic-mask inpainting
// run (StableDiffusionInpaint + imagine::DynamicMaskObserver).
//
// Memory: peak_rss_mib is the whole process's peak (ru_maxrss, loading included; loading maps the safetensors
// file, whose resident pages count too, while it copies the tensors out); run_peak_rss_mib is VmHWM of the input
// drawing and the calls alone, reset through /proc/self/clear_refs after loading (which also lowers ru_maxrss,
// hence the max with the value read before the reset).
//
//   genzi_nn_bench --model DIR --what unet|vae_encode|vae_decode|inpaint50 [--dtype fp32|bf16] [--threads N]
//                  [--repeats R] [--warmup W] [--latent SIDE] [--seed S] [--steps N] [--score-kib K] [--profile]
//
// Inputs are drawn after at::manual_seed(seed) in float32, in diffusers_bench.py's order (the default CPU
// generator gives the same numbers in both), then cast to the dtype. bf16 loads the weights as bfloat16.
// --profile adds one profiled call (libtorch's legacy autograd profiler, main thread) after the timed ones and
// reports its self time by kind of op: convolution, attention, linear (mm, addmm, bmm), norms, rest; genzi's own
// attention and Winograd convolution count as one op each, children included.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/core/runtime.h"
#include "genzi/core/safetensors.h"
#include "genzi/imagine/dynamic_mask_observer.h"
#include "genzi/nn/autoencoder_kl.h"
#include "genzi/nn/clip_tokenizer.h"
#include "genzi/nn/model_folder.h"
#include "genzi/nn/sd_inpaint_pipeline.h"
#include "genzi/nn/unet_2d_condition.h"
#include "process_usage.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct Options {
  fs::path model;
  std::string what;
  std::string dtype = "fp32";
  int threads = 2;
  int repeats = 3;
  int warmup = 1;
  std::int64_t latent = 64;
  std::uint64_t seed = 0;
  int steps = 50;
  std::int64_t score_kib = 0;  // attention score block budget per thread; 0: the library default
  bool profile = false;
};

[[noreturn]] void usage(const std::string& problem) {
  std::cerr << "genzi_nn_bench: " << problem << "\n"
            << "usage: genzi_nn_bench --model DIR --what unet|vae_encode|vae_decode|inpaint50 [--dtype fp32|bf16]\n"
               "       [--threads N] [--repeats R] [--warmup W] [--latent SIDE] [--seed S] [--steps N] [--score-kib K] [--profile]\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--profile") {
      o.profile = true;
      continue;
    }
    if (i + 1 >= argc) usage(flag + " needs a value");
    const std::string value = argv[++i];
    try {
      if (flag == "--model") o.model = value;
      else if (flag == "--what") o.what = value;
      else if (flag == "--dtype") o.dtype = value;
      else if (flag == "--threads") o.threads = std::stoi(value);
      else if (flag == "--repeats") o.repeats = std::stoi(value);
      else if (flag == "--warmup") o.warmup = std::stoi(value);
      else if (flag == "--latent") o.latent = std::stoll(value);
      else if (flag == "--seed") o.seed = std::stoull(value);
      else if (flag == "--steps") o.steps = std::stoi(value);
      else if (flag == "--score-kib") o.score_kib = std::stoll(value);
      else usage("unknown option " + flag);
    } catch (const std::logic_error&) {
      usage(flag + " takes a number, not " + value);
    }
  }
  if (o.model.empty()) usage("--model is required");
  if (o.what != "unet" && o.what != "vae_encode" && o.what != "vae_decode" && o.what != "inpaint50")
    usage("--what must be unet, vae_encode, vae_decode or inpaint50");
  if (o.dtype != "fp32" && o.dtype != "bf16") usage("--dtype must be fp32 or bf16");
  if (o.threads < 1 || o.repeats < 1 || o.warmup < 0 || o.latent < 1 || o.steps < 1)
    usage("--threads, --repeats, --latent and --steps must be >= 1 and --warmup >= 0");
  return o;
}

// VmRSS / VmHWM of /proc/self/status in MiB.
std::optional<double> status_mib(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) {
      std::istringstream values(line.substr(field.size() + 1));
      double kib = 0;
      values >> kib;
      return kib / 1024.0;
    }
  }
  return std::nullopt;
}

// Writing 5 to clear_refs resets VmHWM, so the calls' own peak can be read afterwards.
bool reset_peak_rss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

json optional_json(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

std::string shape_text(at::IntArrayRef shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

// The folder's name, as diffusers_bench.py reports it (a trailing slash ignored).
std::string model_name(const fs::path& dir) {
  const fs::path normal = dir.lexically_normal();
  return (normal.has_filename() ? normal : normal.parent_path()).filename().string();
}

std::vector<std::int64_t> shape_list(at::IntArrayRef shape) { return {shape.begin(), shape.end()}; }

// Tensors in a model folder's weight files: with strict loading (Weights::finish throws on any unused or missing
// tensor) a successful load used every one of them.
std::size_t tensor_count(const fs::path& dir) {
  std::size_t count = 0;
  for (const fs::path& file : genzi::nn::find_model_files(dir, "diffusion_pytorch_model").weights)
    count += genzi::SafetensorsFile(file).header().entries.size();
  return count;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Self time (children subtracted, except in genzi's ranges) of one profiled call on the calling thread, grouped
// by kind of op.
json profile_call(const std::function<at::Tensor()>& call) {
  namespace prof = torch::autograd::profiler;
  prof::enableProfilerLegacy(torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU));
  const Clock::time_point start = Clock::now();
  call();
  const double wall = seconds_since(start);
  const prof::thread_event_lists lists = prof::disableProfilerLegacy();

  const auto kind_of = [](const std::string& name) -> std::string {
    const auto has = [&](const char* part) { return name.find(part) != std::string::npos; };
    if (has("conv")) return "convolution";  // aten's (oneDNN) and genzi::winograd_conv3x3
    if (name == "genzi::attention" || has("softmax")) return "attention";
    if (has("mm") || has("linear")) return "linear (mm, addmm, bmm)";
    if (has("group_norm") || has("layer_norm")) return "group/layer norm";
    return "rest";
  };
  // genzi's own ranges (RECORD_USER_SCOPE: attention, the Winograd convolution) count whole, children included:
  // they run part of their work on the worker threads, whose ops the profiler does not record for this thread.
  const auto is_genzi_range = [](const std::string& name) { return name.rfind("genzi::", 0) == 0; };
  std::map<std::string, double> by_kind;
  std::map<std::string, double> by_op;
  for (const auto& events : lists) {
    struct Open {
      const prof::LegacyEvent* push;
      double children_us;
      bool in_genzi_range;  // some enclosing range is genzi's, which counts this one's time
    };
    std::vector<Open> stack;
    for (const prof::LegacyEvent& event : events) {
      if (event.kind() == prof::EventKind::PushRange) {
        const bool inside = !stack.empty() && (stack.back().in_genzi_range || is_genzi_range(stack.back().push->name()));
        stack.push_back({&event, 0.0, inside});
      } else if (event.kind() == prof::EventKind::PopRange && !stack.empty()) {
        const Open open = stack.back();
        stack.pop_back();
        const double total_us = open.push->cpuElapsedUs(event);
        const std::string name = open.push->name();
        if (!open.in_genzi_range) {
          const double s = (is_genzi_range(name) ? total_us : total_us - open.children_us) * 1e-6;
          by_kind[kind_of(name)] += s;
          by_op[name] += s;
        }
        if (!stack.empty()) stack.back().children_us += total_us;
      }
    }
  }
  std::vector<std::pair<double, std::string>> ops;
  for (const auto& [name, s] : by_op) ops.emplace_back(s, name);
  std::sort(ops.rbegin(), ops.rend());
  json top = json::array();
  for (std::size_t i = 0; i < std::min<std::size_t>(ops.size(), 8); ++i) top.push_back({ops[i].second, ops[i].first});
  return {{"wall_s", wall}, {"self_s_by_kind", by_kind}, {"top_ops_self_s", top}};
}

// unet / vae_encode / vae_decode: the calls diffusers_bench.py times.
json bench_module(const Options& o, at::ScalarType dtype) {
  const std::int64_t side = o.latent;
  std::optional<genzi::nn::UNet2DCondition> unet;
  std::optional<genzi::nn::AutoencoderKL> vae;
  std::size_t tensors = 0;
  const Clock::time_point load_start = Clock::now();
  if (o.what == "unet") {
    unet.emplace(genzi::nn::load_unet_2d_condition(o.model / "unet", dtype));
    if (o.score_kib > 0) unet->set_max_score_bytes(o.score_kib << 10);
    tensors = tensor_count(o.model / "unet");
  } else {
    vae.emplace(genzi::nn::load_autoencoder_kl(o.model / "vae", dtype));
    if (o.score_kib > 0) vae->set_attention_max_score_bytes(o.score_kib << 10);
    tensors = tensor_count(o.model / "vae");
  }
  const double load_s = seconds_since(load_start);
  const double rss_load = genzi::bench::peak_rss_mib();
  const std::optional<double> rss_after_load = status_mib("VmRSS");
  const bool peak_reset = reset_peak_rss();

  at::manual_seed(o.seed);
  std::function<at::Tensor()> call;
  std::string inputs;
  if (unet) {
    const at::Tensor sample = at::randn({2, unet->config().in_channels, side, side}).to(dtype);
    const at::Tensor context = at::randn({2, 77, unet->config().cross_attention_dim.front()}).to(dtype);
    inputs = "sample " + shape_text(sample.sizes()) + ", t 999, context " + shape_text(context.sizes());
    call = [&unet, sample, context] { return unet->forward(sample, std::int64_t{999}, context); };
  } else if (o.what == "vae_encode") {
    const at::Tensor image = (at::rand({1, 3, 8 * side, 8 * side}) * 2 - 1).to(dtype);
    inputs = "image " + shape_text(image.sizes());
    call = [&vae, image] { return vae->encode(image).mean; };
  } else {
    const at::Tensor z = at::randn({1, vae->config().latent_channels, side, side}).to(dtype);
    inputs = "z " + shape_text(z.sizes());
    call = [&vae, z] { return vae->decode_z(z); };
  }

  std::vector<double> times;
  at::Tensor out;
  for (int i = 0; i < o.warmup + o.repeats; ++i) {
    const Clock::time_point start = Clock::now();
    out = call();
    const double elapsed = seconds_since(start);
    if (i >= o.warmup) times.push_back(elapsed);
  }
  const std::optional<double> run_peak = peak_reset ? status_mib("VmHWM") : std::nullopt;
  const at::Tensor values = out.to(at::kFloat);
  json line = {{"side", "genzi"},
               {"model", model_name(o.model)},
               {"what", o.what},
               {"dtype", o.dtype},
               {"threads", at::get_num_threads()},
               {"latent", side},
               {"inputs", inputs},
               {"output", shape_list(out.sizes())},
               {"repeats", times.size()},
               {"median_s", median(times)},
               {"min_s", *std::min_element(times.begin(), times.end())},
               {"times_s", times},
               {"load_s", load_s},
               {"tensors_loaded_strictly", tensors},
               {"peak_rss_load_mib", rss_load},
               {"rss_after_load_mib", optional_json(rss_after_load)},
               {"run_peak_rss_mib", optional_json(run_peak)},
               {"peak_rss_mib", std::max(rss_load, genzi::bench::peak_rss_mib())},
               {"out_abs_mean", values.abs().mean().item<double>()},
               {"finite", values.isfinite().all().item<bool>()},
               {"hugetlb", std::getenv("GLIBC_TUNABLES") != nullptr &&
                               std::string(std::getenv("GLIBC_TUNABLES")).find("glibc.malloc.hugetlb") != std::string::npos},
               {"gomp_spincount", std::getenv("GOMP_SPINCOUNT") != nullptr ? std::getenv("GOMP_SPINCOUNT") : "default"}};
  if (o.profile) line["profile"] = profile_call(call);
  return line;
}

// One whole inpainting run as GenZI's imagine stage makes it: 512² (8·SIDE), guidance 7.5, DPM-Solver++,
// dynamic masks from the human tokens' cross-attention (default settings: updated after steps 0..24).
json bench_inpaint(const Options& o, at::ScalarType dtype) {
  const Clock::time_point load_start = Clock::now();
  genzi::nn::InpaintOptions pipe_options;
  pipe_options.scheduler = "dpm_solver_multistep";
  pipe_options.dtype = dtype;
  genzi::nn::StableDiffusionInpaint pipe = genzi::nn::StableDiffusionInpaint::load(o.model, pipe_options);
  const genzi::nn::ClipTokenizer tokenizer = genzi::nn::ClipTokenizer::load(o.model / "tokenizer");
  const double load_s = seconds_since(load_start);
  const double rss_load = genzi::bench::peak_rss_mib();
  const bool peak_reset = reset_peak_rss();

  const std::int64_t side = 8 * o.latent;
  const std::string prompt = "a photo of a woman sitting on a chair, high quality, detailed";
  const genzi::imagine::DynamicMaskSettings settings{};
  // The reference reads the cross-attention at 16² for 64² latents: the third level, latent side / 4.
  const std::int64_t tokens_side = std::max<std::int64_t>(1, o.latent / 4);
  genzi::imagine::DynamicMaskObserver observer(settings, genzi::imagine::human_token_positions(tokenizer, prompt),
                                               side, side);
  at::manual_seed(o.seed);
  const at::Tensor image = at::rand({1, 3, side, side});
  at::Tensor mask = at::zeros({side, side});
  mask.slice(0, side / 4, 3 * side / 4).slice(1, side / 4, 3 * side / 4).fill_(1.0);
  genzi::nn::SeededNoise noise(o.seed);

  std::vector<Clock::time_point> step_ends;
  const Clock::time_point start = Clock::now();
  const genzi::nn::InpaintRequest request{.image = image,
                                          .mask = mask,
                                          .prompt = prompt,
                                          .negative_prompt = "",
                                          .steps = o.steps,
                                          .guidance = 7.5,
                                          .noise = &noise,
                                          .observer = &observer,
                                          .tokens_side = tokens_side,
                                          .progress = [&step_ends](int, int) { step_ends.push_back(Clock::now()); }};
  const genzi::nn::InpaintResult result = pipe.run(request);
  const Clock::time_point end = Clock::now();
  const double total = std::chrono::duration<double>(end - start).count();

  // Step i's time is the gap to the previous step's end; step 0's also holds the prompt encoding and the first
  // masked-image encoding, and the time after the last step is the VAE decode.
  std::vector<double> steps;
  for (std::size_t i = 0; i < step_ends.size(); ++i)
    steps.push_back(std::chrono::duration<double>(step_ends[i] - (i ? step_ends[i - 1] : start)).count());
  const auto stop = static_cast<std::size_t>(std::clamp(settings.stop, 1, o.steps));
  const std::vector<double> updating(steps.begin() + 1, steps.begin() + static_cast<std::ptrdiff_t>(stop));
  const std::vector<double> frozen(steps.begin() + static_cast<std::ptrdiff_t>(stop), steps.end());
  std::size_t mask_changes = 0;
  for (std::size_t i = 1; i < result.masks.size(); ++i)
    if (!result.masks[i].equal(result.masks[i - 1])) ++mask_changes;

  return {{"side", "genzi"},
          {"model", model_name(o.model)},
          {"what", "inpaint50"},
          {"dtype", o.dtype},
          {"threads", at::get_num_threads()},
          {"latent", o.latent},
          {"inputs", "image " + shape_text(image.sizes()) + ", centre-square mask, prompt \"" + prompt + "\""},
          {"output", shape_list(result.image.sizes())},
          {"steps", steps.size()},
          {"total_s", total},
          {"first_step_s", steps.front()},
          {"step_median_updating_s", updating.empty() ? 0.0 : median(updating)},
          {"step_median_frozen_s", frozen.empty() ? 0.0 : median(frozen)},
          {"decode_s", std::chrono::duration<double>(end - step_ends.back()).count()},
          {"steps_s", steps},
          {"mask_changes", mask_changes},
          {"load_s", load_s},
          {"peak_rss_load_mib", rss_load},
          {"run_peak_rss_mib", optional_json(peak_reset ? status_mib("VmHWM") : std::nullopt)},
          {"peak_rss_mib", std::max(rss_load, genzi::bench::peak_rss_mib())},
          {"out_abs_mean", result.image.abs().mean().item<double>()},
          {"finite", result.image.isfinite().all().item<bool>()}};
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  genzi::runtime::ensure_startup_environment(argc, argv);
  genzi::runtime::configure_threads(options.threads);
  at::NoGradGuard no_grad;
  const at::ScalarType dtype = options.dtype == "bf16" ? at::kBFloat16 : at::kFloat;
  try {
    const json line = options.what == "inpaint50" ? bench_inpaint(options, dtype) : bench_module(options, dtype);
    std::cout << line.dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "genzi_nn_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
