#include "genzi/nn/clip_text_model.h"

#include <gtest/gtest.h>

#include <functional>

#include "bfloat16_parity.h"
#include "clip_oracle_outputs.h"
#include "genzi/core/atomic_file.h"
#include "test_errors.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

constexpr double kTolerance = 1e-4;

void expect_text_parity(const std::string& name, Activation activation, std::int64_t layers) {
  const fs::path dir = test::clip_oracle_dir() / name;
  const auto reference = test::clip_reference(name + "/reference.safetensors");
  const ClipTextModel model = load_clip_text_model(dir, at::kFloat);
  EXPECT_EQ(model.config().hidden_act, activation);
  EXPECT_EQ(model.config().num_hidden_layers, layers);
  const ClipTextOutput out = model.forward(reference.at("input_ids"));
  EXPECT_LT(test::max_abs_difference(out.last_hidden_state, reference.at("last_hidden_state")), kTolerance);
  EXPECT_LT(test::max_abs_difference(out.pooler_output, reference.at("pooler_output")), kTolerance);

}

// genzi's and transformers' bfloat16 outputs with the exact result they approximate (bfloat16_parity.h).
struct Bfloat16Outputs {
  ClipTextOutput genzi;
  std::map<std::string, at::Tensor> reference;
};
Bfloat16Outputs bfloat16_outputs(const std::string& name) {
  auto reference = test::clip_reference(name + "/reference.safetensors");
  ClipTextOutput out = load_clip_text_model(test::clip_oracle_dir() / name, at::kBFloat16).forward(reference.at("input_ids"));
  return {std::move(out), std::move(reference)};
}

void expect_bfloat16_accuracy(const std::string& name) {
  const auto [out, ref] = bfloat16_outputs(name);
  test::expect_bfloat16_accuracy(out.last_hidden_state, ref.at("last_hidden_state_bf16"),
                                 ref.at("last_hidden_state_bf16_exact"), name + " bf16");
  test::expect_bfloat16_accuracy(out.pooler_output, ref.at("pooler_output_bf16"), ref.at("pooler_output_bf16_exact"),
                                 name + " bf16 pooled");
}

void expect_bfloat16_same_kernels(const std::string& name) {
  const auto [out, ref] = bfloat16_outputs(name);
  test::expect_bfloat16_same_kernels(out.last_hidden_state, ref.at("last_hidden_state_bf16"), name + " bf16");
  test::expect_bfloat16_same_kernels(out.pooler_output, ref.at("pooler_output_bf16"), name + " bf16 pooled");
}

// A copy of an oracle text model folder whose weights `edit` changes, saved under `weight_file`.
fs::path edited_copy(const std::string& name, const std::string& weight_file,
                     const std::function<void(std::map<std::string, at::Tensor>&)>& edit) {
  const fs::path source = test::clip_oracle_dir() / "text_sd15";
  const fs::path dir = test::scratch_dir("nn_clip_text_" + name);
  fs::copy_file(source / "config.json", dir / "config.json");
  auto tensors = load_safetensors(source / "model.safetensors");
  edit(tensors);
  save_safetensors(dir / weight_file, tensors);
  return dir;
}

TEST(ClipTextModel, MatchesTransformersSd15StyleQuickGelu) {
  expect_text_parity("text_sd15", Activation::quick_gelu, 2);
}

TEST(ClipTextModel, MatchesTransformersSd2StyleGeluOddLayerCount) { expect_text_parity("text_sd2", Activation::gelu, 3); }

TEST(ClipTextModel, Bfloat16AsAccurateAsTransformers) {
  expect_bfloat16_accuracy("text_sd15");
  expect_bfloat16_accuracy("text_sd2");
}

TEST(ClipTextModel, Bfloat16MatchesTransformersOnTheSameKernels) {
  GENZI_SKIP_UNLESS_SAME_BFLOAT16_KERNELS();
  expect_bfloat16_same_kernels("text_sd15");
  expect_bfloat16_same_kernels("text_sd2");
}

TEST(ClipTextModel, LoadsTheFp16VariantAndIgnoresPositionIds) {
  const fs::path dir = edited_copy("fp16", "model.fp16.safetensors", [](auto& tensors) {
    for (auto& [name, tensor] : tensors) tensor = tensor.to(at::kHalf);
    tensors["text_model.embeddings.position_ids"] = at::arange(77, at::kLong).unsqueeze(0);  // older exports
  });
  const auto reference = test::clip_reference("text_sd15/reference.safetensors");
  const ClipTextModel model = load_clip_text_model(dir, at::kFloat);
  const ClipTextOutput out = model.forward(reference.at("input_ids"));
  // fp16-rounded weights: close to the float32 reference, not equal.
  const double difference = test::max_abs_difference(out.last_hidden_state, reference.at("last_hidden_state"));
  EXPECT_GT(difference, 0.0);
  EXPECT_LT(difference, 5e-2);
}

TEST(ClipTextModel, StrictLoadingNamesEveryBadTensor) {
  const fs::path dir = edited_copy("broken", "model.safetensors", [](auto& tensors) {
    tensors.erase("text_model.final_layer_norm.bias");
    tensors["text_model.encoder.layers.1.mlp.fc1.weight"] = at::zeros({47, 32});
    tensors["text_model.extra.weight"] = at::zeros({2});
  });
  test::expect_error([&] { load_clip_text_model(dir, at::kFloat); },
                     {"text_encoder", "text_model.final_layer_norm.bias: missing, expected [32]",
                      "text_model.encoder.layers.1.mlp.fc1.weight: shape [47, 32], expected [48, 32]",
                      "text_model.extra.weight: unexpected", (dir / "model.safetensors").string()});
}

TEST(ClipTextModel, ConfigDefaultsAreTransformers431s) {
  const ClipTextConfig config = clip_text_config_from_json(JsonConfig("c.json", nlohmann::json::object()));
  EXPECT_EQ(config.vocab_size, 49408);
  EXPECT_EQ(config.hidden_size, 512);
  EXPECT_EQ(config.intermediate_size, 2048);
  EXPECT_EQ(config.num_hidden_layers, 12);
  EXPECT_EQ(config.num_attention_heads, 8);
  EXPECT_EQ(config.max_position_embeddings, 77);
  EXPECT_EQ(config.hidden_act, Activation::quick_gelu);
  EXPECT_DOUBLE_EQ(config.layer_norm_eps, 1e-5);
}

TEST(ClipTextModel, ConfigErrorsNameTheField) {
  test::expect_error([] { clip_text_config_from_json(JsonConfig("c.json", {{"hidden_act", "relu6"}})); },
                     {"c.json", "hidden_act", "relu6"});
  test::expect_error(
      [] { clip_text_config_from_json(JsonConfig("c.json", {{"hidden_size", 30}, {"num_attention_heads", 4}})); },
      {"c.json", "num_attention_heads", "divisor"});
  test::expect_error([] { clip_text_config_from_json(JsonConfig("c.json", {{"num_hidden_layers", "two"}})); },
                     {"c.json", "num_hidden_layers", "an integer"});
}

TEST(ClipTextModel, RejectsBadInputIds) {
  const ClipTextModel model = load_clip_text_model(test::clip_oracle_dir() / "text_sd15", at::kFloat);
  test::expect_error([&] { model.forward(at::zeros({1, 78}, at::kLong)); }, {"input_ids", "[1, 78]", "1..77"});
  test::expect_error([&] { model.forward(at::full({1, 5}, 1000, at::kLong)); }, {"input_ids", "1000", "0..999"});
  test::expect_error([&] { model.forward(at::zeros({1, 5})); }, {"input_ids", "integer"});
}

TEST(ClipTextModel, PoolsAtTheFirstLargestId) {
  const ClipTextModel model = load_clip_text_model(test::clip_oracle_dir() / "text_sd15", at::kFloat);
  const at::Tensor ids = at::tensor({998, 5, 999, 7, 999, 999}, at::kLong).unsqueeze(0);
  const ClipTextOutput out = model.forward(ids);
  EXPECT_TRUE(at::equal(out.pooler_output[0], out.last_hidden_state[0][2]));
}

}  // namespace
}  // namespace genzi::nn
