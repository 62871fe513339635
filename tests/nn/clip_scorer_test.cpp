#include "genzi/nn/clip_scorer.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clip_oracle_outputs.h"
#include "genzi/core/atomic_file.h"
#include "test_errors.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

// transformers end to end (CLIPTokenizer, CLIPImageProcessor, CLIPModel): tests/oracle/clip_oracle.py score.json.
TEST(ClipScorer, MatchesTransformersFromPromptAndImages) {
  const fs::path dir = test::clip_oracle_dir() / "clip";
  const nlohmann::json reference = nlohmann::json::parse(read_file(dir / "score.json"));
  std::vector<Image8> views;
  for (const auto& name : reference["images"]) views.push_back(read_image(test::clip_oracle_dir() / name.get<std::string>()));
  const ClipScorer scorer = ClipScorer::load(dir);
  ASSERT_EQ(reference["scores"].size(), 2u);
  for (const auto& expected : reference["scores"]) {
    const std::string prompt = expected["prompt"];
    const at::Tensor ids = scorer.prompt_ids(prompt);
    EXPECT_EQ(std::vector<std::int64_t>(ids.data_ptr<std::int64_t>(), ids.data_ptr<std::int64_t>() + ids.numel()),
              expected["input_ids"].get<std::vector<std::int64_t>>())
        << prompt;
    const std::vector<double> cosines = scorer.view_cosines(views, prompt);
    const std::vector<double> want = expected["cosines"];
    ASSERT_EQ(cosines.size(), want.size());
    for (std::size_t v = 0; v < want.size(); ++v) EXPECT_NEAR(cosines[v], want[v], 1e-4) << prompt << " view " << v;
    EXPECT_NEAR(scorer.score(views, prompt), expected["score"].get<double>(), 1e-4);
  }
}

TEST(ClipScorer, AFolderWithoutItsTokenizerIsNamed) {
  const fs::path source = test::clip_oracle_dir() / "clip";
  const fs::path dir = test::scratch_dir("nn_clip_scorer_no_tokenizer");
  for (const char* file : {"config.json", "model.safetensors", "preprocessor_config.json", "vocab.json"})
    fs::copy_file(source / file, dir / file, fs::copy_options::overwrite_existing);
  test::expect_error([&] { ClipScorer::load(dir); }, {"merges.txt", "tokenizer"});
}

}  // namespace
}  // namespace genzi::nn
