#include "genzi/nn/unet_2d_condition.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/tensor_io.h"
#include "bfloat16_parity.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

// The oracle's models and reference tensors, made once per test run.
const fs::path& oracle_dir() {
  static const fs::path dir = [] {
    const fs::path out = test::scratch_dir("nn_unet_oracle");
    test::run_oracle("unet_oracle.py", "--out '" + out.string() + "'", out);
    return out;
  }();
  return dir;
}

double max_abs_difference(const at::Tensor& a, const at::Tensor& b) { return (a - b).abs().max().item<double>(); }

// Within 1e-4 relative to the reference's largest magnitude, or 1e-4 · `floor` absolute when that is larger.
void expect_close(const at::Tensor& actual, const at::Tensor& expected, const std::string& what, double floor = 1.0) {
  ASSERT_EQ(actual.sizes(), expected.sizes()) << what;
  const double tolerance = 1e-4 * std::max(floor, expected.abs().max().item<double>());
  EXPECT_LT(max_abs_difference(actual, expected), tolerance) << what;
}

void expect_parity(const std::string& name) {
  const fs::path& dir = oracle_dir();
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const std::map<std::string, at::Tensor> io = load_safetensors(dir / (name + "_io.safetensors"));
  const UNet2DCondition unet = load_unet_2d_condition(dir / name);
  const at::Tensor& timestep = io.at("timestep");
  const at::Tensor& text = io.at("encoder_hidden_states");

  CrossAttentionCapture capture{.tokens_side = io.at("tokens_side").item<std::int64_t>(), .maps = {}};
  at::Tensor out, out_odd;
  {
    at::NoGradGuard no_grad;
    // A 0-d timestep goes through the integer overload, as a Python int would.
    out = timestep.dim() == 0 ? unet.forward(io.at("sample"), timestep.item<std::int64_t>(), text, &capture)
                              : unet.forward(io.at("sample"), timestep, text, &capture);
    out_odd = unet.forward(io.at("sample_odd"), timestep, text);
  }
  expect_close(out, io.at("out"), name + " out");
  expect_close(out_odd, io.at("out_odd"), name + " out_odd");

  std::size_t expected_maps = 0;
  while (io.count("map." + std::to_string(expected_maps)) != 0) ++expected_maps;
  ASSERT_GT(expected_maps, 0u);
  ASSERT_EQ(capture.maps.size(), expected_maps);
  for (std::size_t k = 0; k < expected_maps; ++k) {
    const at::Tensor& expected = io.at("map." + std::to_string(k));
    EXPECT_EQ(capture.maps[k].size(1), capture.tokens_side * capture.tokens_side);
    // Probabilities are around 1/77: relative to their own scale, not to 1.
    expect_close(capture.maps[k], expected, name + " map." + std::to_string(k), 0.0);
  }
}

TEST(UnetParity, Sd15StyleConvProjectionsAndOneHeadCount) { expect_parity("sd15"); }

TEST(UnetParity, Sd2StyleLinearProjectionsAndHeadCountList) { expect_parity("sd2"); }

// The odd-sized latent: at the 16² one, sd15's deepest attention has too few products for torch's bfloat16
// baddbmm to sum in float32 (see unet_oracle.py).
void expect_unet_bfloat16_parity(const std::string& name, bool same_kernels) {
  const fs::path& dir = oracle_dir();
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const std::map<std::string, at::Tensor> io = load_safetensors(dir / (name + "_io.safetensors"));
  const UNet2DCondition unet = load_unet_2d_condition(dir / name, at::kBFloat16);
  EXPECT_EQ(unet.dtype(), at::kBFloat16);
  at::NoGradGuard no_grad;
  const at::Tensor out = unet.forward(io.at("sample_odd").to(at::kBFloat16), io.at("timestep"),
                                      io.at("encoder_hidden_states").to(at::kBFloat16));
  if (same_kernels)
    test::expect_bfloat16_same_kernels(out, io.at("out_odd_bf16"), name + " out_odd");
  else
    test::expect_bfloat16_accuracy(out, io.at("out_odd_bf16"), io.at("out_odd_bf16_exact"), name + " out_odd");
}

TEST(UnetParity, Sd15StyleBfloat16AsAccurateAsDiffusers) { expect_unet_bfloat16_parity("sd15", false); }

TEST(UnetParity, Sd2StyleBfloat16AsAccurateAsDiffusers) { expect_unet_bfloat16_parity("sd2", false); }

TEST(UnetParity, Sd15StyleBfloat16OnTheSameKernels) {
  GENZI_SKIP_UNLESS_SAME_BFLOAT16_KERNELS();
  expect_unet_bfloat16_parity("sd15", true);
}

TEST(UnetParity, Sd2StyleBfloat16OnTheSameKernels) {
  GENZI_SKIP_UNLESS_SAME_BFLOAT16_KERNELS();
  expect_unet_bfloat16_parity("sd2", true);
}

TEST(UnetParity, TimestepEmbeddingPutsCosineFirst) {
  const at::Tensor emb = timestep_embedding(at::tensor({0, 500}, at::kLong), 8, true, 0);
  ASSERT_EQ(emb.sizes(), (std::vector<std::int64_t>{2, 8}));
  // t = 0: cos = 1 then sin = 0; t = 500, first frequency 1: cos(500), sin(500).
  EXPECT_TRUE(at::allclose(emb[0], at::tensor({1.f, 1.f, 1.f, 1.f, 0.f, 0.f, 0.f, 0.f})));
  EXPECT_NEAR(emb[1][0].item<double>(), std::cos(500.0), 1e-4);
  EXPECT_NEAR(emb[1][4].item<double>(), std::sin(500.0), 1e-4);
}

// A copy of the oracle's sd15 folder whose config.json has `field` set to `value`.
fs::path folder_with_config(const std::string& test, const std::string& field, const nlohmann::json& value) {
  const fs::path source = oracle_dir() / "sd15";
  const fs::path dir = test::scratch_dir("nn_unet_" + test);
  fs::copy_file(source / "diffusion_pytorch_model.safetensors", dir / "diffusion_pytorch_model.safetensors");
  nlohmann::json config = nlohmann::json::parse(read_file(source / "config.json"));
  config[field] = value;
  write_file_atomically(dir / "config.json", config.dump(2));
  return dir;
}

TEST(UnetLoading, MissingTensorIsNamed) {
  const fs::path source = oracle_dir() / "sd15";
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const fs::path dir = test::scratch_dir("nn_unet_missing");
  fs::copy_file(source / "config.json", dir / "config.json");
  std::map<std::string, at::Tensor> tensors = load_safetensors(source / "diffusion_pytorch_model.safetensors");
  const std::string dropped = "up_blocks.2.attentions.1.transformer_blocks.0.attn2.to_k.weight";
  ASSERT_EQ(tensors.erase(dropped), 1u);
  save_safetensors(dir / "diffusion_pytorch_model.safetensors", tensors);
  test::expect_error([&] { load_unet_2d_condition(dir); }, {"unet", dropped + ": missing"});
}

TEST(UnetLoading, UnsupportedBlockTypeNamesConfigAndField) {
  const nlohmann::json types = {"CrossAttnDownBlock2D", "SimpleCrossAttnDownBlock2D", "CrossAttnDownBlock2D", "DownBlock2D"};
  const fs::path dir = folder_with_config("block_type", "down_block_types", types);
  test::expect_error([&] { load_unet_2d_condition(dir); }, {"config.json", "down_block_types", "SimpleCrossAttnDownBlock2D"});
}

TEST(UnetLoading, NonDefaultFeaturesAreRefused) {
  test::expect_error([&] { load_unet_2d_condition(folder_with_config("class_embed", "class_embed_type", "timestep")); },
                     {"config.json", "class_embed_type", "timestep"});
  test::expect_error([&] { load_unet_2d_condition(folder_with_config("only_cross", "only_cross_attention", true)); },
                     {"config.json", "only_cross_attention"});
  test::expect_error([&] { load_unet_2d_condition(folder_with_config("shift", "resnet_time_scale_shift", "scale_shift")); },
                     {"config.json", "resnet_time_scale_shift", "scale_shift"});
  test::expect_error([&] { load_unet_2d_condition(folder_with_config("heads", "num_attention_heads", 4)); },
                     {"config.json", "num_attention_heads"});
}

}  // namespace
}  // namespace genzi::nn
