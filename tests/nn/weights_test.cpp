#include "genzi/nn/weights.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "genzi/core/tensor_io.h"
#include "genzi/nn/layers.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

fs::path write_checkpoint(const std::string& name, const std::map<std::string, at::Tensor>& tensors) {
  const fs::path path = test::scratch_dir("nn_weights_" + name) / "model.safetensors";
  save_safetensors(path, tensors);
  return path;
}

TEST(Weights, TakesTensorsConvertedToTheRequestedDtype) {
  const at::Tensor weight = at::randn({4, 3}).to(at::kHalf);
  const fs::path path = write_checkpoint("dtype", {{"fc.weight", weight}, {"fc.bias", at::ones({4}, at::kHalf)}});
  Weights weights({path}, at::kFloat, "test");
  const Linear fc = load_linear(weights, "fc", 3, 4);
  EXPECT_EQ(fc.weight.scalar_type(), at::kFloat);
  EXPECT_TRUE(at::equal(fc.weight, weight.to(at::kFloat)));
  EXPECT_NO_THROW(weights.finish());
}

TEST(Weights, FinishListsEveryProblemAtOnce) {
  const fs::path path = write_checkpoint("problems", {{"a.weight", at::zeros({2, 2})},
                                                      {"b.weight", at::zeros({3})},
                                                      {"stray", at::zeros({1})},
                                                      {"position_ids", at::zeros({1, 77}, at::kLong)}});
  Weights weights({path}, at::kFloat, "text_encoder");
  EXPECT_EQ(weights.take("a.weight", {2, 3}).sizes(), (std::vector<std::int64_t>{2, 3}));  // a zero stand-in
  weights.take("b.weight", {3});
  weights.take("c.weight", {5});
  weights.ignore("position_ids");
  test::expect_error([&] { weights.finish(); },
                     {"text_encoder", "3 problems", "a.weight: shape [2, 2], expected [2, 3]", "c.weight: missing",
                      "stray: unexpected", path.string()});
}

TEST(Weights, LegacyNamesAreReadThroughAliases) {
  const fs::path path = write_checkpoint("alias", {{"attn.query.weight", at::eye(2)}});
  Weights weights({path}, at::kFloat, "vae");
  weights.alias("attn.to_q.weight", "attn.query.weight");
  EXPECT_TRUE(at::equal(weights.take("attn.to_q.weight", {2, 2}), at::eye(2)));
  EXPECT_NO_THROW(weights.finish());  // the legacy tensor counts as used
}

TEST(Layers, ActivationsByConfigName) {
  const at::Tensor x = at::linspace(-3, 3, 13);
  EXPECT_TRUE(at::allclose(activate(activation_from_name("quick_gelu", "c.json", "hidden_act"), x),
                           x * at::sigmoid(1.702 * x)));
  EXPECT_TRUE(at::allclose(activate(activation_from_name("gelu", "c.json", "hidden_act"), x), at::gelu(x)));
  test::expect_error([] { activation_from_name("relu6", "c.json", "hidden_act"); }, {"c.json", "hidden_act", "relu6"});
}

}  // namespace
}  // namespace genzi::nn

namespace genzi::nn {
namespace {

// The check-only mode must not read tensor bytes. Once Weights has parsed the header, the file is cut back to
// the header alone: a read of the mapped tensor bytes would then die of SIGBUS, as the control shows.
TEST(Weights, MetaDeviceChecksShapesWithoutReadingTensorBytes) {
  const fs::path path = write_checkpoint("meta", {{"big.weight", at::ones({64, 32})},
                                                  {"small.weight", at::ones({3}, at::kHalf)}});
  Weights meta({path}, at::kFloat, "unet", at::kMeta);
  Weights cpu({path}, at::kFloat, "unet");
  std::uint64_t header_bytes = 0;
  {
    const SafetensorsFile file(path);
    header_bytes = file.header().data_offset;
  }
  fs::resize_file(path, header_bytes);

  const at::Tensor big = meta.take("big.weight", {64, 32});
  EXPECT_TRUE(big.is_meta());
  EXPECT_EQ(big.sizes(), (std::vector<std::int64_t>{64, 32}));
  EXPECT_EQ(big.scalar_type(), at::kFloat);
  // Shape problems are still found and reported together.
  EXPECT_TRUE(meta.take("small.weight", {4}).is_meta());
  meta.take("absent.weight", {2});
  test::expect_error([&] { meta.finish(); },
                     {"unet", "2 problems", "small.weight: shape [3], expected [4]", "absent.weight: missing"});

  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(cpu.take("big.weight", {64, 32}), "");
}

}  // namespace
}  // namespace genzi::nn
