#pragma once
// The CLIP byte-level BPE tokenizer, at id parity with transformers 4.31's slow `CLIPTokenizer` as the SD
// pipelines call it (`padding="max_length", max_length=77, truncation=True`) when ftfy is not installed, i.e.
// with its BasicTokenizer text cleaning. Plain C++ (no torch); ICU supplies the Unicode categories, NFC and
// lower-casing that std::regex cannot.
//
// Pipeline: split out the special tokens (bos/eos/unk/pad and any additional ones, as transformers' added-token
// trie does) -> per remaining chunk: drop control characters, whitespace to spaces, space out CJK ideographs,
// NFC, split on whitespace, lower-case -> the CLIP pre-tokenizer regex -> bytes to unicode -> BPE with `</w>`
// -> vocab ids.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace genzi::nn {

// One pre-tokenizer piece of a prompt (a run of letters, one digit, a run of punctuation, a contraction, or a
// special token) and the tokens it became: ids [first, first + count) of ClipTokenizer::encode.
struct ClipPiece {
  std::string text;  // the cleaned, lower-cased piece (UTF-8), before the byte-to-unicode map
  std::size_t first = 0;
  std::size_t count = 0;
};

struct ClipEncoding {
  std::vector<std::int64_t> ids;  // content ids: no BOS/EOS, not truncated, not padded
  std::vector<ClipPiece> pieces;
};

class ClipTokenizer {
 public:
  // Reads a tokenizer folder: vocab.json and merges.txt (required), tokenizer_config.json and
  // special_tokens_map.json (optional; the latter wins, as in transformers) for the special tokens and
  // model_max_length. Throws genzi::Error naming the file and field on anything missing or malformed.
  static ClipTokenizer load(const std::filesystem::path& folder);

  // Content ids without BOS/EOS, truncation or padding (`tokenizer(text, add_special_tokens=False)`).
  std::vector<std::int64_t> encode(std::string_view text) const;
  ClipEncoding encode_with_pieces(std::string_view text) const;

  // BOS + content cut to max_length - 2 + EOS, padded with the pad id to max_length: the SD pipeline's call.
  std::vector<std::int64_t> encode_padded(std::string_view text) const { return encode_padded(text, model_max_length_); }
  std::vector<std::int64_t> encode_padded(std::string_view text, std::size_t max_length) const;

  // Positions in encode_padded(text, max_length) of the tokens of every occurrence of `word` in `text`, an
  // occurrence being a run of pieces equal to the pieces of `word` (so "man" is not found inside "woman").
  // Tokens cut off by truncation are left out. Throws genzi::Error when `word` has no pieces.
  std::vector<std::size_t> word_positions(std::string_view text, std::string_view word) const {
    return word_positions(text, word, model_max_length_);
  }
  std::vector<std::size_t> word_positions(std::string_view text, std::string_view word, std::size_t max_length) const;

  std::int64_t bos_id() const { return bos_id_; }
  std::int64_t eos_id() const { return eos_id_; }
  std::int64_t pad_id() const { return pad_id_; }
  std::int64_t unk_id() const { return unk_id_; }
  std::size_t model_max_length() const { return model_max_length_; }
  std::size_t vocab_size() const { return vocab_.size(); }
  std::size_t merge_count() const { return merge_ranks_.size(); }

 private:
  ClipTokenizer() = default;
  std::int64_t token_id(const std::string& token) const;
  void encode_chunk(const std::u32string& chunk, ClipEncoding& out) const;
  void encode_piece(const std::u32string& piece, ClipEncoding& out) const;
  std::vector<std::string> bpe(const std::vector<std::string>& symbols) const;

  std::unordered_map<std::string, std::int64_t> vocab_;
  std::unordered_map<std::string, std::size_t> merge_ranks_;  // key: "first second"
  std::vector<std::u32string> special_tokens_;                // never split, never cleaned
  std::int64_t bos_id_ = 0;
  std::int64_t eos_id_ = 0;
  std::int64_t pad_id_ = 0;
  std::int64_t unk_id_ = 0;
  std::size_t model_max_length_ = 0;
};

}  // namespace genzi::nn
