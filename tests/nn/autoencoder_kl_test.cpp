#include "genzi/nn/autoencoder_kl.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "genzi/core/tensor_io.h"
#include "bfloat16_parity.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

// tests/oracle/vae_oracle.py's output, made once for the whole suite.
const fs::path& oracle_dir() {
  static const fs::path dir = test::scratch_dir("nn_autoencoder_kl_oracle");
  static bool made = false;
  if (!made) {
    test::run_oracle("vae_oracle.py", "make --out '" + dir.string() + "'", dir);
    made = !::testing::Test::HasFatalFailure();
  }
  return dir;
}

std::map<std::string, at::Tensor> reference(const std::string& name) {
  return load_safetensors(oracle_dir() / name / "reference.safetensors");
}

// Max-abs error, relative to the reference's magnitude when that exceeds 1.
void expect_close(const at::Tensor& actual, const at::Tensor& expected, const std::string& what) {
  ASSERT_EQ(actual.sizes(), expected.sizes()) << what;
  const double error = (actual.to(at::kFloat) - expected).abs().max().item<double>();
  const double scale = std::max(1.0, expected.abs().max().item<double>());
  EXPECT_LE(error, 1e-4 * scale) << what << ": max abs error " << error << " at magnitude " << scale;
}

void expect_matches_diffusers(const std::string& name, const std::string& folder) {
  const auto ref = reference(name);
  const AutoencoderKL vae = load_autoencoder_kl(oracle_dir() / name / folder);
  const std::string what = name + "/" + folder;
  const GaussianPosterior posterior = vae.encode(ref.at("image"));
  expect_close(posterior.mean, ref.at("mean"), what + " mean");
  expect_close(posterior.mode(), ref.at("mean"), what + " mode");
  expect_close(posterior.logvar, ref.at("logvar"), what + " logvar");
  expect_close(posterior.std, ref.at("std"), what + " std");
  expect_close(vae.encode_to_latents(ref.at("image"), ref.at("noise")), ref.at("latents"), what + " latents");
  expect_close(vae.decode(ref.at("latents")), ref.at("decoded"), what + " decoded");
  expect_close(vae.decode_z(ref.at("mean")), ref.at("decoded_mean"), what + " decoded mean");
}

// In bfloat16: the posterior of both cases, and three_blocks' decode. two_blocks' peaked attention makes its
// bfloat16 decode ill-conditioned: diffusers' own result moves by 0.24 with the thread count and by 0.99 between a
// batch and its images decoded one by one (its float32 decode stays within 1e-4), so no rule can hold for it.
// `same_kernels`: the strict rule instead of the accuracy one (bfloat16_parity.h).
void expect_bfloat16_matches_diffusers(const std::string& name, bool decode, bool same_kernels) {
  const auto ref = reference(name);
  const AutoencoderKL vae = load_autoencoder_kl(oracle_dir() / name / "vae", at::kBFloat16);
  EXPECT_EQ(vae.dtype(), at::kBFloat16);
  const auto check = [&](const at::Tensor& actual, const std::string& key) {
    if (same_kernels)
      test::expect_bfloat16_same_kernels(actual, ref.at(key + "_bf16"), name + " " + key);
    else
      test::expect_bfloat16_accuracy(actual, ref.at(key + "_bf16"), ref.at(key + "_bf16_exact"), name + " " + key);
  };
  const GaussianPosterior posterior = vae.encode(ref.at("image").to(at::kBFloat16));
  check(posterior.mean, "mean");
  check(posterior.logvar, "logvar");
  if (decode) check(vae.decode_z(ref.at("z_bf16")), "decoded");
}

TEST(AutoencoderKl, Bfloat16AsAccurateAsDiffusers) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  expect_bfloat16_matches_diffusers("two_blocks", false, false);
  expect_bfloat16_matches_diffusers("three_blocks", true, false);
}

TEST(AutoencoderKl, Bfloat16MatchesDiffusersOnTheSameKernels) {
  GENZI_SKIP_UNLESS_SAME_BFLOAT16_KERNELS();
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  expect_bfloat16_matches_diffusers("two_blocks", false, true);
  expect_bfloat16_matches_diffusers("three_blocks", true, true);
}

void copy_folder(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  fs::copy(from, to, fs::copy_options::overwrite_existing | fs::copy_options::recursive);
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

TEST(AutoencoderKl, MatchesDiffusersWithCurrentAttentionNames) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  expect_matches_diffusers("two_blocks", "vae");
  expect_matches_diffusers("three_blocks", "vae");
}

TEST(AutoencoderKl, MatchesDiffusersWithLegacyAttentionNames) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  expect_matches_diffusers("two_blocks", "vae_legacy");
  expect_matches_diffusers("three_blocks", "vae_legacy");
}

TEST(AutoencoderKl, SizesComeFromTheConfig) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const AutoencoderKL vae = load_autoencoder_kl(oracle_dir() / "three_blocks" / "vae");
  EXPECT_EQ(vae.config().block_out_channels, (std::vector<std::int64_t>{16, 32, 32}));
  EXPECT_EQ(vae.config().latent_channels, 3);
  EXPECT_EQ(vae.config().norm_num_groups, 8);
  EXPECT_DOUBLE_EQ(vae.config().scaling_factor, 0.13025);
  EXPECT_EQ(vae.encode(at::zeros({1, 3, 16, 24})).mean.sizes(), (std::vector<std::int64_t>{1, 3, 4, 6}));
}

TEST(AutoencoderKl, ChunkedMidAttentionEqualsOneChunk) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const auto ref = reference("two_blocks");
  AutoencoderKL vae = load_autoencoder_kl(oracle_dir() / "two_blocks" / "vae");
  const at::Tensor one_chunk_mean = vae.encode(ref.at("image")).mean;
  const at::Tensor one_chunk_image = vae.decode(ref.at("latents"));
  // The mid block sees 24×32 = 768 positions: a budget of 7 score rows splits them into 110 chunks.
  vae.set_attention_max_score_bytes(2 * 768 * 4 * 7);
  // The chunks sum in another order; the decoder's Winograd convolutions (nn/winograd_conv.h, about 1e-5 of the
  // magnitude) then round the two slightly different inputs differently.
  EXPECT_LT((vae.encode(ref.at("image")).mean - one_chunk_mean).abs().max().item<double>(), 1e-5);
  EXPECT_LT((vae.decode(ref.at("latents")) - one_chunk_image).abs().max().item<double>(), 5e-5);
}

TEST(AutoencoderKl, MissingTensorIsNamed) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const fs::path dir = test::scratch_dir("nn_autoencoder_kl_missing");
  copy_folder(oracle_dir() / "two_blocks" / "vae", dir);
  auto tensors = load_safetensors(dir / "diffusion_pytorch_model.safetensors");
  ASSERT_EQ(tensors.erase("decoder.mid_block.attentions.0.to_k.weight"), 1u);
  save_safetensors(dir / "diffusion_pytorch_model.safetensors", tensors);
  test::expect_error([&] { load_autoencoder_kl(dir); },
                     {"vae", "1 problems", "decoder.mid_block.attentions.0.to_k.weight: missing, expected [64, 64]"});
}

TEST(AutoencoderKl, ConfigDisagreeingWithWeightsListsMisshapedTensors) {
  ASSERT_NO_FATAL_FAILURE(oracle_dir());
  const fs::path dir = test::scratch_dir("nn_autoencoder_kl_misshaped");
  copy_folder(oracle_dir() / "two_blocks" / "vae", dir);
  const JsonConfig original = read_json_config(dir / "config.json");
  nlohmann::json json = original.json();
  json["block_out_channels"] = {32, 48};
  write_text(dir / "config.json", json.dump(2));
  test::expect_error([&] { load_autoencoder_kl(dir); },
                     {"vae weights do not match",
                      "encoder.down_blocks.1.resnets.0.conv1.weight: shape [64, 32, 3, 3], expected [48, 32, 3, 3]",
                      "encoder.down_blocks.1.resnets.0.conv_shortcut.weight: shape [64, 32, 1, 1], expected [48, 32, 1, 1]",
                      "encoder.down_blocks.1.resnets.1.conv2.weight: shape [64, 64, 3, 3], expected [48, 48, 3, 3]",
                      "more"});
}

TEST(AutoencoderKl, ConfigDefaultsAndRefusals) {
  const AutoencoderKlConfig defaults = autoencoder_kl_config_from_json(JsonConfig("vae/config.json", nlohmann::json::object()));
  EXPECT_DOUBLE_EQ(defaults.scaling_factor, 0.18215);  // old configs lack the field
  EXPECT_EQ(defaults.block_out_channels, (std::vector<std::int64_t>{64}));
  EXPECT_EQ(defaults.layers_per_block, 1);
  EXPECT_EQ(defaults.norm_num_groups, 32);
  EXPECT_TRUE(defaults.use_quant_conv && defaults.use_post_quant_conv && defaults.mid_block_add_attention);

  nlohmann::json attention_blocks = {{"block_out_channels", {32, 64}},
                                     {"down_block_types", {"DownEncoderBlock2D", "AttnDownEncoderBlock2D"}},
                                     {"up_block_types", {"UpDecoderBlock2D", "UpDecoderBlock2D"}}};
  test::expect_error([&] { autoencoder_kl_config_from_json(JsonConfig("vae/config.json", attention_blocks)); },
                     {"vae/config.json", "down_block_types", "AttnDownEncoderBlock2D"});
  nlohmann::json short_list = {{"block_out_channels", {32, 64}}, {"up_block_types", {"UpDecoderBlock2D"}}};
  test::expect_error([&] { autoencoder_kl_config_from_json(JsonConfig("vae/config.json", short_list)); },
                     {"vae/config.json", "down_block_types", "differ in length"});
}

TEST(AutoencoderKl, PosteriorSampleNeedsNoiseOfItsShape) {
  GaussianPosterior posterior{.mean = at::zeros({1, 4, 2, 2}), .logvar = at::zeros({1, 4, 2, 2}),
                              .std = at::full({1, 4, 2, 2}, 2.0)};
  EXPECT_TRUE(at::equal(posterior.sample(at::ones({1, 4, 2, 2})), at::full({1, 4, 2, 2}, 2.0)));
  test::expect_error([&] { posterior.sample(at::ones({1, 4, 2, 3})); }, {"noise", "(1, 4, 2, 3)"});
}

}  // namespace
}  // namespace genzi::nn
