#include "genzi/nn/clip_tokenizer.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "genzi/core/atomic_file.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {

// ---- parity with transformers' CLIPTokenizer (tests/oracle/clip_tokenizer_oracle.py) ----

struct Reference {
  std::filesystem::path dir;
  nlohmann::json json;
};

// The oracle writes two tokenizer folders and the reference ids once per test process.
const Reference& reference() {
  static Reference cached;
  if (cached.json.is_null()) {
    const auto dir = test::scratch_dir("nn_clip_tokenizer_oracle");
    test::run_oracle("clip_tokenizer_oracle.py", "'" + dir.string() + "'", dir);
    if (::testing::Test::HasFatalFailure()) return cached;
    cached.dir = dir;
    cached.json = nlohmann::json::parse(read_file(dir / "reference.json"));
  }
  return cached;
}

std::string escaped(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7F) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02x", c);
      out += buffer;
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  return out;
}

void expect_parity(const std::string& folder) {
  const Reference& ref = reference();
  ASSERT_FALSE(ref.json.is_null());
  const ClipTokenizer tokenizer = ClipTokenizer::load(ref.dir / folder);
  const nlohmann::json& expected = ref.json.at(folder);
  EXPECT_EQ(tokenizer.pad_id(), expected.at("pad_id").get<std::int64_t>());
  EXPECT_EQ(tokenizer.bos_id(), expected.at("bos_id").get<std::int64_t>());
  EXPECT_EQ(tokenizer.eos_id(), expected.at("eos_id").get<std::int64_t>());
  EXPECT_EQ(tokenizer.vocab_size(), expected.at("vocab_size").get<std::size_t>());
  EXPECT_EQ(tokenizer.merge_count(), expected.at("merge_count").get<std::size_t>());
  EXPECT_EQ(tokenizer.model_max_length(), 77u);

  const auto& prompts = ref.json.at("prompts");
  ASSERT_GE(prompts.size(), 200u);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < prompts.size(); ++i) {
    const std::string prompt = prompts[i].get<std::string>();
    const auto padded = expected.at("padded")[i].get<std::vector<std::int64_t>>();
    const auto ids = expected.at("ids")[i].get<std::vector<std::int64_t>>();
    const auto got_padded = tokenizer.encode_padded(prompt);
    const auto got_ids = tokenizer.encode(prompt);
    if (got_padded != padded || got_ids != ids) {
      if (++mismatches <= 5) {
        ADD_FAILURE() << folder << " prompt " << i << " '" << escaped(prompt) << "': ids "
                      << ::testing::PrintToString(got_ids) << ", transformers " << ::testing::PrintToString(ids);
      }
    }
  }
  EXPECT_EQ(mismatches, 0u) << "of " << prompts.size() << " prompts";
}

TEST(ClipTokenizerParity, MatchesTransformersWithTheSd15Folder) { expect_parity("sd15"); }

TEST(ClipTokenizerParity, MatchesTransformersWithTheSd2Folder) { expect_parity("sd2"); }

TEST(ClipTokenizerParity, PadIdDiffersBetweenSd15AndSd2) {
  const Reference& ref = reference();
  ASSERT_FALSE(ref.json.is_null());
  const ClipTokenizer sd15 = ClipTokenizer::load(ref.dir / "sd15");
  const ClipTokenizer sd2 = ClipTokenizer::load(ref.dir / "sd2");
  EXPECT_EQ(sd15.pad_id(), sd15.eos_id());
  EXPECT_EQ(sd2.pad_id(), 0);  // "!" is the first byte symbol
  const auto a = sd15.encode_padded("a man");
  const auto b = sd2.encode_padded("a man");
  ASSERT_EQ(a.size(), 77u);
  EXPECT_EQ(a.back(), sd15.eos_id());
  EXPECT_EQ(b.back(), 0);
  EXPECT_TRUE(std::equal(a.begin(), a.begin() + 4, b.begin()));  // BOS a man EOS
  // The SD2 pad token "!" is a special token too, so transformers never merges it with its neighbours.
  EXPECT_NE(sd15.encode("wow!!"), sd2.encode("wow!!"));
  EXPECT_EQ(sd2.encode("!!"), (std::vector<std::int64_t>{0, 0}));
}

TEST(ClipTokenizerParity, WordPositionsPointAtTheWordsTokens) {
  const Reference& ref = reference();
  ASSERT_FALSE(ref.json.is_null());
  const ClipTokenizer tokenizer = ClipTokenizer::load(ref.dir / "sd15");
  const std::string prompt = "a man and a woman, the Man smiles; a photorealistic portrait";
  const auto padded = tokenizer.encode_padded(prompt);
  for (const std::string word : {"man", "woman", "photorealistic"}) {
    const auto word_ids = tokenizer.encode(word);
    const auto positions = tokenizer.word_positions(prompt, word);
    const std::size_t occurrences = word == "man" ? 2 : 1;
    ASSERT_EQ(positions.size(), occurrences * word_ids.size()) << word;
    for (std::size_t k = 0; k < positions.size(); ++k) {
      EXPECT_EQ(padded[positions[k]], word_ids[k % word_ids.size()]) << word << " position " << positions[k];
    }
  }
  EXPECT_EQ(tokenizer.word_positions(prompt, "MAN"), tokenizer.word_positions(prompt, "man"));
  EXPECT_EQ(tokenizer.word_positions(prompt, "a man").size(), 1 + tokenizer.encode("man").size());
  EXPECT_TRUE(tokenizer.word_positions(prompt, "dog").empty());
  EXPECT_EQ(tokenizer.word_positions("a man", "man").front(), 2u);  // after BOS and "a"

  std::string long_prompt;
  for (int i = 0; i < 80; ++i) long_prompt += "a ";
  EXPECT_TRUE(tokenizer.word_positions(long_prompt + "man", "man").empty());  // truncated away
  EXPECT_EQ(tokenizer.word_positions(long_prompt + "man", "man", 200).size(), tokenizer.encode("man").size());
  test::expect_error([&] { tokenizer.word_positions(prompt, " \t"); }, {"word", "no tokens"});
}

// ---- small hand-made folders ----

// bytes_to_unicode in CLIP's vocab order (printable bytes first, so "!" is id 0), written out again so the test
// does not trust the code under test.
std::vector<std::string> byte_symbols() {
  auto utf8 = [](int cp) {
    std::string s;
    if (cp < 0x80) {
      s.push_back(static_cast<char>(cp));
    } else {
      s.push_back(static_cast<char>(0xC0 | (cp >> 6)));
      s.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
    return s;
  };
  std::vector<std::string> out;
  auto printable = [](int b) { return (b >= 0x21 && b <= 0x7E) || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE && b <= 0xFF); };
  for (int b = 0; b < 256; ++b) {
    if (printable(b)) out.push_back(utf8(b));
  }
  int next = 256;
  for (int b = 0; b < 256; ++b) {
    if (!printable(b)) out.push_back(utf8(next++));
  }
  return out;
}

struct Folder {
  std::vector<std::string> merges = {"m a", "ma n</w>", "w o"};
  std::vector<std::string> extra_tokens = {"ma", "man</w>", "wo"};
  std::string tokenizer_config = R"({"model_max_length": 77, "pad_token": "<|endoftext|>"})";
  std::string special_tokens_map;  // none when empty
};

std::filesystem::path write_folder(const std::string& name, const Folder& folder) {
  const auto dir = test::scratch_dir(name);
  nlohmann::json vocab = nlohmann::json::object();
  for (const std::string& symbol : byte_symbols()) vocab[symbol] = vocab.size();
  for (const std::string& symbol : byte_symbols()) vocab[symbol + "</w>"] = vocab.size();
  for (const std::string& token : folder.extra_tokens) vocab[token] = vocab.size();
  vocab["<|startoftext|>"] = vocab.size();
  vocab["<|endoftext|>"] = vocab.size();
  write_file_atomically(dir / "vocab.json", vocab.dump());
  std::string merges = "#version: 0.2\n";
  for (const std::string& line : folder.merges) merges += line + "\n";
  write_file_atomically(dir / "merges.txt", merges);
  write_file_atomically(dir / "tokenizer_config.json", folder.tokenizer_config);
  if (!folder.special_tokens_map.empty()) write_file_atomically(dir / "special_tokens_map.json", folder.special_tokens_map);
  return dir;
}

TEST(ClipTokenizer, MergesByRankAndMarksTheWordEnd) {
  const ClipTokenizer tokenizer = ClipTokenizer::load(write_folder("nn_clip_tokenizer_merges", {}));
  EXPECT_EQ(tokenizer.merge_count(), 3u);
  EXPECT_EQ(tokenizer.bos_id(), 515);
  EXPECT_EQ(tokenizer.eos_id(), 516);
  // "woman</w>": m+a (rank 0), ma+n</w> (rank 1), w+o (rank 2).
  EXPECT_EQ(tokenizer.encode("woman"), (std::vector<std::int64_t>{514, 513}));
  EXPECT_EQ(tokenizer.encode("man"), (std::vector<std::int64_t>{513}));
  // "man" not at a word end: "ma" + "n" ('n' is byte symbol 0x6E - 0x21 = 77).
  EXPECT_EQ(tokenizer.encode("mans"), (std::vector<std::int64_t>{512, 77, 256 + 82}));
  // Digits are pieces of their own; a single-symbol piece gets "</w>" too.
  EXPECT_EQ(tokenizer.encode("42"), (std::vector<std::int64_t>{256 + 19, 256 + 17}));
  const auto padded = tokenizer.encode_padded("woman woman woman", 5);
  EXPECT_EQ(padded, (std::vector<std::int64_t>{515, 514, 513, 514, 516}));
  EXPECT_EQ(tokenizer.encode_padded("", 4), (std::vector<std::int64_t>{515, 516, 516, 516}));
}

TEST(ClipTokenizer, WordPositionsDoNotFindAWordInsideAnother) {
  const ClipTokenizer tokenizer = ClipTokenizer::load(write_folder("nn_clip_tokenizer_inside", {}));
  // "woman" ends with the token of "man", but it is not the word "man".
  ASSERT_EQ(tokenizer.encode("woman").back(), tokenizer.encode("man").front());
  EXPECT_EQ(tokenizer.word_positions("a woman and a man", "man"), (std::vector<std::size_t>{8}));  // "and" is 3 tokens
  EXPECT_EQ(tokenizer.word_positions("a woman and a man", "woman"), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(tokenizer.word_positions("man's man", "man"), (std::vector<std::size_t>{1, 4}));
}

TEST(ClipTokenizer, SpecialTokensMapOverridesTokenizerConfig) {
  Folder folder;
  folder.special_tokens_map = R"({"pad_token": "!", "bos_token": {"content": "<|startoftext|>", "lstrip": false}})";
  const ClipTokenizer tokenizer = ClipTokenizer::load(write_folder("nn_clip_tokenizer_map", folder));
  EXPECT_EQ(tokenizer.pad_id(), 0);
  EXPECT_EQ(tokenizer.encode_padded("", 3), (std::vector<std::int64_t>{515, 516, 0}));
}

TEST(ClipTokenizer, RejectsMissingAndMalformedFiles) {
  const auto empty = test::scratch_dir("nn_clip_tokenizer_empty");
  test::expect_error([&] { ClipTokenizer::load(empty); }, {"vocab.json", "not found"});

  const auto no_merges = write_folder("nn_clip_tokenizer_no_merges", {});
  std::filesystem::remove(no_merges / "merges.txt");
  test::expect_error([&] { ClipTokenizer::load(no_merges); }, {"merges.txt", "not found"});

  Folder bad_line;
  bad_line.merges = {"m a", "ma n </w>"};
  test::expect_error([&] { ClipTokenizer::load(write_folder("nn_clip_tokenizer_bad_line", bad_line)); },
                     {"merges.txt", "line 3", "two symbols", "ma n </w>"});

  Folder lacks_result;
  lacks_result.extra_tokens = {"ma", "wo"};
  test::expect_error([&] { ClipTokenizer::load(write_folder("nn_clip_tokenizer_lacks_result", lacks_result)); },
                     {"vocab.json", "man</w>", "merges.txt", "line 3"});

  Folder lacks_pad;
  lacks_pad.tokenizer_config = R"({"pad_token": "<pad>"})";
  test::expect_error([&] { ClipTokenizer::load(write_folder("nn_clip_tokenizer_lacks_pad", lacks_pad)); },
                     {"vocab.json", "pad_token", "<pad>"});

  Folder bad_length;
  bad_length.tokenizer_config = R"({"model_max_length": "long"})";
  test::expect_error([&] { ClipTokenizer::load(write_folder("nn_clip_tokenizer_bad_length", bad_length)); },
                     {"tokenizer_config.json", "model_max_length", "an integer"});

  const auto bad_id = write_folder("nn_clip_tokenizer_bad_id", {});
  write_file_atomically(bad_id / "vocab.json", R"({"a": "one"})");
  test::expect_error([&] { ClipTokenizer::load(bad_id); }, {"vocab.json", "integer id"});

  const auto lacks_bytes = write_folder("nn_clip_tokenizer_lacks_bytes", {});
  write_file_atomically(lacks_bytes / "vocab.json", R"({"a": 0})");
  test::expect_error([&] { ClipTokenizer::load(lacks_bytes); }, {"vocab.json", "byte symbol"});
}

TEST(ClipTokenizer, RejectsInvalidUtf8AndTinyLengths) {
  const ClipTokenizer tokenizer = ClipTokenizer::load(write_folder("nn_clip_tokenizer_utf8", {}));
  test::expect_error([&] { tokenizer.encode("ab\xC3"); }, {"UTF-8", "byte offset 2"});
  test::expect_error([&] { tokenizer.encode("\xED\xA0\x80"); }, {"UTF-8"});  // an encoded surrogate
  test::expect_error([&] { tokenizer.encode_padded("a", 1); }, {"max_length", "at least 2"});
}

}  // namespace
}  // namespace genzi::nn
