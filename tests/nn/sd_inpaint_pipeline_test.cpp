#include "genzi/nn/sd_inpaint_pipeline.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "genzi/core/tensor_io.h"
#include "genzi/nn/json_config.h"
#include "bfloat16_parity.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

constexpr const char* kPrompt = "a woman sitting on a chair, photo";
constexpr const char* kNegative = "blurry, low quality";
constexpr int kSteps = 10;
constexpr std::int64_t kSide = 4;  // the oracle's 8×8 latent has its 4×4 cross-attention layers in down 1, mid, up 0

// tests/oracle/sd_inpaint_oracle.py's pipeline folder and reference run, made once for the whole suite.
const fs::path& oracle_dir() {
  static const fs::path dir = test::scratch_dir("nn_sd_inpaint_oracle");
  static bool made = false;
  if (!made) {
    test::run_oracle("sd_inpaint_oracle.py",
                     fmt::format("--out '{}' --prompt '{}' --negative '{}' --steps {} --side {}", dir.string(), kPrompt,
                                 kNegative, kSteps, kSide),
                     dir);
    made = !::testing::Test::HasFatalFailure();
  }
  return dir;
}

const std::map<std::string, at::Tensor>& reference() {
  static const auto tensors = load_safetensors(oracle_dir() / "reference.safetensors");
  return tensors;
}

double max_abs(const at::Tensor& a, const at::Tensor& b) { return (a.to(at::kFloat) - b).abs().max().item<double>(); }

// Records every step's attention; optionally returns `replacement` after step `change_at`.
class RecordingObserver : public InpaintObserver {
 public:
  std::optional<at::Tensor> after_step(const InpaintStep& step) override {
    attention.push_back(step.attention);
    timesteps.push_back(step.timestep);
    if (step.index == change_at) return replacement;
    return std::nullopt;
  }
  std::vector<std::vector<at::Tensor>> attention;
  std::vector<std::int64_t> timesteps;
  int change_at = -1;
  at::Tensor replacement;
};

InpaintRequest reference_request(NoiseSource& noise, InpaintObserver* observer) {
  InpaintRequest request;
  request.image = reference().at("image");
  request.mask = reference().at("mask");
  request.prompt = kPrompt;
  request.negative_prompt = kNegative;
  request.steps = kSteps;
  request.guidance = 7.5;
  request.noise = &noise;
  request.observer = observer;
  request.tokens_side = kSide;
  return request;
}

std::vector<at::Tensor> reference_noise() {
  return {reference().at("initial_noise"), reference().at("posterior_noise")};
}

StableDiffusionInpaint& pipeline() {
  static StableDiffusionInpaint pipe = StableDiffusionInpaint::load(oracle_dir() / "pipeline");
  return pipe;
}

TEST(StableDiffusionInpaint, MatchesDiffusers) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  EXPECT_EQ(pipeline().vae_scale_factor(), 8);
  ReplayNoise noise(reference_noise());
  RecordingObserver observer;
  int progress_calls = 0;
  InpaintRequest request = reference_request(noise, &observer);
  request.progress = [&](int done, int total) {
    ++progress_calls;
    EXPECT_EQ(done, progress_calls);
    EXPECT_EQ(total, kSteps);
  };
  const InpaintResult result = pipeline().run(request);

  EXPECT_EQ(noise.consumed(), 2u);
  EXPECT_EQ(progress_calls, kSteps);
  ASSERT_EQ(result.image.sizes(), reference().at("output").sizes());
  EXPECT_LE(max_abs(result.image, reference().at("output")), 1e-3);
  EXPECT_LE(max_abs(result.latents, reference().at("latents")), 1e-3);

  const at::Tensor timesteps = reference().at("timesteps");
  ASSERT_EQ(observer.timesteps.size(), static_cast<std::size_t>(kSteps));
  for (int i = 0; i < kSteps; ++i) EXPECT_EQ(observer.timesteps[i], timesteps[i].item<std::int64_t>()) << i;

  const at::Tensor maps = reference().at("maps");  // [steps, layers, side², 77]
  ASSERT_EQ(observer.attention.size(), static_cast<std::size_t>(kSteps));
  for (int i = 0; i < kSteps; ++i) {
    ASSERT_EQ(static_cast<std::int64_t>(observer.attention[i].size()), maps.size(1)) << "step " << i;
    const at::Tensor step_maps = at::cat(observer.attention[i]);
    ASSERT_EQ(step_maps.sizes(), maps[i].sizes());
    EXPECT_LE(max_abs(step_maps, maps[i]), 1e-4) << "step " << i;
  }

  const at::Tensor binarised = (reference().at("mask") >= 0.5).to(at::kFloat);
  ASSERT_EQ(result.masks.size(), static_cast<std::size_t>(kSteps));
  for (const at::Tensor& mask : result.masks) EXPECT_TRUE(mask.equal(binarised));
}

// The whole run in bfloat16 against diffusers' pipeline loaded with torch_dtype=torch.bfloat16, from the noise it
// drew (its posterior noise is drawn in bfloat16, ours in float32 and cast, so the test replays its draw).
InpaintResult bfloat16_run() {
  InpaintOptions options;
  options.dtype = at::kBFloat16;
  StableDiffusionInpaint pipe = StableDiffusionInpaint::load(oracle_dir() / "pipeline", options);
  ReplayNoise noise({reference().at("initial_noise"), reference().at("posterior_noise_bf16")});
  InpaintResult result = pipe.run(reference_request(noise, nullptr));
  EXPECT_EQ(noise.consumed(), 2u);
  return result;
}

TEST(StableDiffusionInpaint, Bfloat16AsAccurateAsDiffusers) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const InpaintResult result = bfloat16_run();
  // The image is float32 holding the bfloat16 decode's values, so the cast back is exact.
  test::expect_bfloat16_accuracy(result.image.to(at::kBFloat16), reference().at("output_bf16"),
                                 reference().at("output_bf16_exact"), "image");
  test::expect_bfloat16_accuracy(result.latents, reference().at("latents_bf16"), reference().at("latents_bf16_exact"),
                                 "latents");
}

TEST(StableDiffusionInpaint, Bfloat16MatchesDiffusersOnTheSameKernels) {
  GENZI_SKIP_UNLESS_SAME_BFLOAT16_KERNELS();
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const InpaintResult result = bfloat16_run();
  test::expect_bfloat16_same_kernels(result.image.to(at::kBFloat16), reference().at("output_bf16"), "image");
  test::expect_bfloat16_same_kernels(result.latents, reference().at("latents_bf16"), "latents");
}

TEST(StableDiffusionInpaint, MaskChangeReencodesAndDrawsOneMoreNoise) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  ReplayNoise plain_noise(reference_noise());
  const InpaintResult plain = pipeline().run(reference_request(plain_noise, nullptr));

  std::vector<at::Tensor> draws = reference_noise();
  draws.push_back(at::randn({1, 4, 8, 8}, at::make_generator<at::CPUGeneratorImpl>(5)));
  ReplayNoise noise(draws);
  RecordingObserver observer;
  observer.change_at = 2;
  observer.replacement = at::zeros({64, 64});
  observer.replacement.narrow(1, 0, 32).fill_(0.8);  // the left half
  const InpaintResult changed = pipeline().run(reference_request(noise, &observer));

  EXPECT_EQ(noise.consumed(), 3u);
  EXPECT_GT(max_abs(changed.image, plain.image), 1e-3);
  // Steps 0..2 ran before the change; the result's first three steps equal the unchanged run's.
  const at::Tensor binarised = (reference().at("mask") >= 0.5).to(at::kFloat);
  const at::Tensor replaced = (observer.replacement >= 0.5).to(at::kFloat);
  ASSERT_EQ(changed.masks.size(), static_cast<std::size_t>(kSteps));
  for (int i = 0; i < kSteps; ++i) EXPECT_TRUE(changed.masks[i].equal(i <= 2 ? binarised : replaced)) << i;

  ReplayNoise short_noise(reference_noise());  // no draw left for the re-encoding
  test::expect_error([&] { pipeline().run(reference_request(short_noise, &observer)); },
                     {"replayed noise exhausted", "draw 3"});
}

TEST(StableDiffusionInpaint, RunsWithoutGuidanceAtScaleOne) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  ReplayNoise noise(reference_noise());
  RecordingObserver observer;
  InpaintRequest request = reference_request(noise, &observer);
  request.guidance = 1.0;
  request.steps = 2;
  const InpaintResult result = pipeline().run(request);
  EXPECT_EQ(result.image.sizes(), reference().at("output").sizes());
  ASSERT_EQ(observer.attention.size(), 2u);
  EXPECT_EQ(observer.attention[0][0].size(0), 1);  // one batch: no negative half to drop
}

TEST(StableDiffusionInpaint, RefusesFourChannelUnet) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const fs::path dir = test::scratch_dir("nn_sd_inpaint_four_channels");
  fs::copy(oracle_dir() / "pipeline", dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  nlohmann::json config = read_json_config(dir / "unet" / "config.json").json();
  config["in_channels"] = 4;
  std::ofstream(dir / "unet" / "config.json", std::ios::trunc) << config.dump(2);
  test::expect_error([&] { StableDiffusionInpaint::load(dir); }, {"unet", "in_channels", "4", "9"});
}

TEST(StableDiffusionInpaint, RefusesImageSizeNotAMultipleOfEight) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  SeededNoise noise(1);
  InpaintRequest request = reference_request(noise, nullptr);
  request.image = at::full({1, 3, 60, 64}, 0.5);
  request.mask = at::zeros({60, 64});
  test::expect_error([&] { pipeline().run(request); }, {"multiple", "64x60", "multiples of 8"});
}

TEST(StableDiffusionInpaint, SeededNoiseRepeatsForTheSameSeed) {
  SeededNoise a(42), b(42), c(43);
  const at::Tensor first = a.next({2, 3});
  EXPECT_TRUE(first.equal(b.next({2, 3})));
  EXPECT_FALSE(first.equal(c.next({2, 3})));
  EXPECT_FALSE(first.equal(a.next({2, 3})));
}

}  // namespace
}  // namespace genzi::nn
