#include "genzi/nn/clip_tokenizer.h"

#include <unicode/locid.h>
#include <unicode/normalizer2.h>
#include <unicode/uchar.h>
#include <unicode/unistr.h>
#include <unicode/utf8.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <optional>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/nn/json_config.h"

namespace genzi::nn {
namespace {

// transformers keeps merges.txt lines 1 .. 49152 - 256 - 2 (line 0 is the "#version" header).
constexpr std::size_t kMaxMerges = 49152 - 256 - 2;
// Used when tokenizer_config.json has no model_max_length: the CLIP text encoders' position count.
constexpr std::size_t kDefaultMaxLength = 77;
constexpr std::string_view kEndOfWord = "</w>";
// The reference is Python 3.11, whose unicodedata is Unicode 14.0; ICU 72 knows Unicode 15.0. Code points
// assigned after 14.0 are treated as unassigned (category Cn), which the cleaning step then drops, as Python does.
constexpr std::array<std::uint8_t, U_MAX_VERSION_LENGTH> kReferenceUnicode = {14, 0, 0, 0};

// ---- UTF-8 ----

std::u32string decode_utf8(std::string_view text) {
  std::u32string out;
  out.reserve(text.size());
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text.data());
  const auto length = static_cast<std::int32_t>(text.size());
  std::int32_t i = 0;
  while (i < length) {
    const std::int32_t start = i;
    UChar32 c = 0;
    U8_NEXT(bytes, i, length, c);
    if (c < 0) {
      throw Error("the text is not valid UTF-8",
                  {.field = "text", .value = "byte offset " + std::to_string(start), .expected = "valid UTF-8"});
    }
    out.push_back(static_cast<char32_t>(c));
  }
  return out;
}

void append_utf8(std::string& out, char32_t c) {
  if (c < 0x80) {
    out.push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (c >> 6)));
    out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (c >> 12)));
    out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (c >> 18)));
    out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
  }
}

std::string encode_utf8(std::u32string_view text) {
  std::string out;
  for (char32_t c : text) append_utf8(out, c);
  return out;
}

// ---- Unicode properties, as Python 3.11 (unicodedata 14.0) and the `regex` module see them ----

std::int8_t category(char32_t c) {
  UVersionInfo age;
  u_charAge(static_cast<UChar32>(c), age);
  if (std::memcmp(age, kReferenceUnicode.data(), U_MAX_VERSION_LENGTH) > 0) return U_UNASSIGNED;
  return u_charType(static_cast<UChar32>(c));
}

bool is_letter(char32_t c) {  // \p{L}
  const std::int8_t t = category(c);
  return t >= U_UPPERCASE_LETTER && t <= U_OTHER_LETTER;
}

bool is_number(char32_t c) {  // \p{N}
  const std::int8_t t = category(c);
  return t == U_DECIMAL_DIGIT_NUMBER || t == U_LETTER_NUMBER || t == U_OTHER_NUMBER;
}

// Python's str.isspace (what str.split() splits on). After cleaning, the regex's \s matches the same characters.
bool is_python_space(char32_t c) {
  return (c >= 0x09 && c <= 0x0D) || (c >= 0x1C && c <= 0x20) || c == 0x85 || c == 0xA0 || c == 0x1680 ||
         (c >= 0x2000 && c <= 0x200A) || c == 0x2028 || c == 0x2029 || c == 0x202F || c == 0x205F || c == 0x3000;
}

// transformers' _is_control: categories C* except tab, newline and carriage return.
bool is_control(char32_t c) {
  if (c == U'\t' || c == U'\n' || c == U'\r') return false;
  const std::int8_t t = category(c);
  return t == U_UNASSIGNED || t == U_CONTROL_CHAR || t == U_FORMAT_CHAR || t == U_PRIVATE_USE_CHAR ||
         t == U_SURROGATE;
}

// transformers' _is_whitespace.
bool is_whitespace(char32_t c) {
  return c == U' ' || c == U'\t' || c == U'\n' || c == U'\r' || category(c) == U_SPACE_SEPARATOR;
}

// BasicTokenizer._is_chinese_char: the CJK ideograph blocks.
bool is_cjk(char32_t c) {
  return (c >= 0x4E00 && c <= 0x9FFF) || (c >= 0x3400 && c <= 0x4DBF) || (c >= 0x20000 && c <= 0x2A6DF) ||
         (c >= 0x2A700 && c <= 0x2B73F) || (c >= 0x2B740 && c <= 0x2B81F) || (c >= 0x2B820 && c <= 0x2CEAF) ||
         (c >= 0xF900 && c <= 0xFAFF) || (c >= 0x2F800 && c <= 0x2FA1F);
}

icu::UnicodeString to_icu(std::u32string_view text) {
  icu::UnicodeString out;
  for (char32_t c : text) out.append(static_cast<UChar32>(c));
  return out;
}

std::u32string from_icu(const icu::UnicodeString& text) {
  std::u32string out;
  for (std::int32_t i = 0; i < text.length();) {
    const UChar32 c = text.char32At(i);
    out.push_back(static_cast<char32_t>(c));
    i += U16_LENGTH(c);
  }
  return out;
}

std::u32string nfc(std::u32string_view text) {
  UErrorCode status = U_ZERO_ERROR;
  const icu::Normalizer2* normalizer = icu::Normalizer2::getNFCInstance(status);
  if (U_FAILURE(status)) throw Error(std::string("ICU has no NFC normaliser: ") + u_errorName(status));
  const icu::UnicodeString normalized = normalizer->normalize(to_icu(text), status);
  if (U_FAILURE(status)) throw Error(std::string("ICU NFC normalisation failed: ") + u_errorName(status));
  return from_icu(normalized);
}

// Python's str.lower(): full case mapping with the Final_Sigma context, no locale tailoring (ICU's root locale).
std::u32string lower(std::u32string_view text) {
  icu::UnicodeString u = to_icu(text);
  u.toLower(icu::Locale::getRoot());
  return from_icu(u);
}

// ---- transformers' BasicTokenizer(strip_accents=False, do_split_on_punc=False).tokenize ----

std::vector<std::u32string> basic_tokenize(const std::u32string& text) {
  std::u32string cleaned;
  cleaned.reserve(text.size());
  for (char32_t c : text) {
    if (c == 0 || c == 0xFFFD || is_control(c)) continue;
    if (is_whitespace(c)) {
      cleaned.push_back(U' ');
    } else if (is_cjk(c)) {
      cleaned.push_back(U' ');
      cleaned.push_back(c);
      cleaned.push_back(U' ');
    } else {
      cleaned.push_back(c);
    }
  }
  const std::u32string normalized = nfc(cleaned);
  std::vector<std::u32string> words;
  std::size_t i = 0;
  while (i < normalized.size()) {
    if (is_python_space(normalized[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < normalized.size() && !is_python_space(normalized[end])) ++end;
    words.push_back(lower(std::u32string_view(normalized).substr(i, end - i)));  // per word, as Python lowers
    i = end;
  }
  return words;
}

// ---- the pre-tokenizer regex ----
// <\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+  (IGNORECASE)

// One pattern character against one text character, case-insensitively as the `regex` module folds
// (simple case folding: the long s U+017F matches 's', the Kelvin sign matches 'k').
bool folds_equal(char32_t text, char32_t pattern) {
  if (text == pattern) return true;
  if (pattern >= U'a' && pattern <= U'z' && text == pattern - 0x20) return true;
  return (pattern == U's' && text == 0x017F) || (pattern == U'k' && text == 0x212A);
}

bool matches_at(std::u32string_view text, std::size_t at, std::u32string_view pattern) {
  if (text.size() - at < pattern.size()) return false;
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    if (!folds_equal(text[at + k], pattern[k])) return false;
  }
  return true;
}

// The regex's character classes. Under IGNORECASE the `regex` module tests a class against a character's case
// variants too, which singles out U+0345 COMBINING GREEK YPOGEGRAMMENI (Mn, but its variants are the letter
// iota): it fits neither [\p{L}] nor [^\s\p{L}\p{N}], so like whitespace it belongs to no piece. (An exhaustive
// scan of Unicode 14 finds no other such character.)
enum class RegexClass { kLetter, kNumber, kOther, kNone };

RegexClass regex_class(char32_t c) {
  if (is_python_space(c) || c == 0x0345) return RegexClass::kNone;
  if (is_letter(c)) return RegexClass::kLetter;
  if (is_number(c)) return RegexClass::kNumber;
  return RegexClass::kOther;
}

// Length of the regex match at `at`, or 0 when no alternative matches there (the regex skips the character).
std::size_t piece_length(std::u32string_view text, std::size_t at) {
  for (std::u32string_view literal : {std::u32string_view(U"<|startoftext|>"), std::u32string_view(U"<|endoftext|>")}) {
    if (matches_at(text, at, literal)) return literal.size();
  }
  if (text[at] == U'\'') {
    for (std::u32string_view suffix : {U"s", U"t", U"re", U"ve", U"m", U"ll", U"d"}) {
      if (matches_at(text, at + 1, suffix)) return 1 + suffix.size();
    }
  }
  switch (const RegexClass kind = regex_class(text[at])) {
    case RegexClass::kNone:
      return 0;
    case RegexClass::kNumber:
      return 1;  // [\p{N}]: one digit per piece
    case RegexClass::kLetter:
    case RegexClass::kOther: {
      std::size_t end = at + 1;
      while (end < text.size() && regex_class(text[end]) == kind) ++end;
      return end - at;
    }
  }
  return 0;
}

// ---- byte-level symbols ----

// bytes_to_unicode: printable bytes keep their code point, the other 68 take 256, 257, ... in byte order.
const std::array<std::string, 256>& byte_symbols() {
  static const std::array<std::string, 256> table = [] {
    std::array<std::string, 256> out;
    char32_t next = 256;
    for (int b = 0; b < 256; ++b) {
      const bool printable = (b >= 0x21 && b <= 0x7E) || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE && b <= 0xFF);
      out[static_cast<std::size_t>(b)] = encode_utf8(std::u32string(1, printable ? static_cast<char32_t>(b) : next++));
    }
    return out;
  }();
  return table;
}

std::string merge_key(const std::string& first, const std::string& second) { return first + ' ' + second; }

// ---- config files ----

// A special token given as "text" or as an AddedToken object {"content": "text", ...}; nullopt when absent/null.
std::optional<std::string> special_token(const JsonConfig& config, const std::string& field) {
  if (!config.has(field)) return std::nullopt;
  const nlohmann::json& value = config.json().at(field);
  if (value.is_string()) return value.get<std::string>();
  if (value.is_object() && value.contains("content") && value.at("content").is_string()) {
    return value.at("content").get<std::string>();
  }
  throw Error("special token has the wrong type", {.file = config.file().string(), .field = field, .value = value.dump(),
                                                   .expected = "a string or an object with a string \"content\""});
}

std::vector<std::string> additional_special_tokens(const JsonConfig& config) {
  const std::string field = "additional_special_tokens";
  std::vector<std::string> out;
  if (!config.has(field)) return out;
  const nlohmann::json& list = config.json().at(field);
  const ErrorContext context{.file = config.file().string(), .field = field, .value = list.dump(),
                             .expected = "a list of strings or AddedToken objects"};
  require(list.is_array(), "special token list has the wrong type", context);
  for (const nlohmann::json& value : list) {
    if (value.is_string()) {
      out.push_back(value.get<std::string>());
    } else if (value.is_object() && value.contains("content") && value.at("content").is_string()) {
      out.push_back(value.at("content").get<std::string>());
    } else {
      throw Error("special token has the wrong type", context);
    }
  }
  return out;
}

struct SpecialTokens {
  std::string bos = "<|startoftext|>";  // CLIPTokenizer's constructor defaults
  std::string eos = "<|endoftext|>";
  std::string unk = "<|endoftext|>";
  std::string pad = "<|endoftext|>";
  std::vector<std::string> additional;

  void override_from(const JsonConfig& config) {
    if (auto token = special_token(config, "bos_token")) bos = *token;
    if (auto token = special_token(config, "eos_token")) eos = *token;
    if (auto token = special_token(config, "unk_token")) unk = *token;
    if (auto token = special_token(config, "pad_token")) pad = *token;
    if (config.has("additional_special_tokens")) additional = additional_special_tokens(config);
  }
};

std::unordered_map<std::string, std::int64_t> read_vocab(const std::filesystem::path& file) {
  const JsonConfig config = read_json_config(file);
  std::unordered_map<std::string, std::int64_t> vocab;
  vocab.reserve(config.json().size());
  for (const auto& [token, id] : config.json().items()) {
    if (!id.is_number_integer()) {
      throw Error("vocabulary entry is not an integer id",
                  {.file = file.string(), .field = token, .value = id.dump(), .expected = "an integer id"});
    }
    vocab.emplace(token, id.get<std::int64_t>());
  }
  return vocab;
}

bool is_ascii_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::vector<std::string> split_ascii_space(std::string_view line) {
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (i < line.size()) {
    if (is_ascii_space(line[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < line.size() && !is_ascii_space(line[end])) ++end;
    parts.emplace_back(line.substr(i, end - i));
    i = end;
  }
  return parts;
}

// merges.txt as transformers reads it: the whole file stripped, line 0 (the "#version" header) skipped, then at
// most kMaxMerges "first second" lines whose index is the merge's rank (a repeated pair keeps its last rank).
std::unordered_map<std::string, std::size_t> read_merges(const std::filesystem::path& file,
                                                         const std::unordered_map<std::string, std::int64_t>& vocab,
                                                         const std::filesystem::path& vocab_file) {
  require(std::filesystem::exists(file), "tokenizer file not found", {.file = file.string(), .expected = "merges.txt"});
  const std::string text = read_file(file);
  std::size_t begin = 0;
  std::size_t end = text.size();
  while (begin < end && is_ascii_space(text[begin])) ++begin;
  while (end > begin && is_ascii_space(text[end - 1])) --end;
  const std::string_view body = std::string_view(text).substr(begin, end - begin);

  std::unordered_map<std::string, std::size_t> ranks;
  std::size_t line_start = body.find('\n');  // skips the header line
  std::size_t line_number = 1;               // 0-based, as the rank + 1
  while (line_start != std::string_view::npos && line_number <= kMaxMerges) {
    const std::size_t line_end = body.find('\n', line_start + 1);
    const std::string_view line = body.substr(line_start + 1, line_end == std::string_view::npos
                                                                  ? std::string_view::npos
                                                                  : line_end - line_start - 1);
    const std::vector<std::string> parts = split_ascii_space(line);
    const std::string where = "line " + std::to_string(line_number + 1);
    if (parts.size() != 2) {
      throw Error("merges line is not a pair of symbols", {.file = file.string(), .field = where,
                                                            .value = std::string(line),
                                                            .expected = "two symbols separated by a space"});
    }
    const std::string merged = parts[0] + parts[1];
    if (!vocab.contains(merged)) {
      throw Error("vocabulary lacks the result of a merge",
                  {.file = vocab_file.string(), .field = merged,
                   .expected = "an entry for the merge on " + where + " of " + file.string()});
    }
    ranks[merge_key(parts[0], parts[1])] = line_number - 1;
    line_start = line_end;
    ++line_number;
  }
  return ranks;
}

}  // namespace

ClipTokenizer ClipTokenizer::load(const std::filesystem::path& folder) {
  ClipTokenizer tokenizer;
  const std::filesystem::path vocab_file = folder / "vocab.json";
  tokenizer.vocab_ = read_vocab(vocab_file);
  for (const std::string& symbol : byte_symbols()) {
    for (const std::string& form : {symbol, symbol + std::string(kEndOfWord)}) {
      require(tokenizer.vocab_.contains(form), "vocabulary lacks a byte symbol",
              {.file = vocab_file.string(), .field = form, .expected = "all 512 byte-level symbols"});
    }
  }
  tokenizer.merge_ranks_ = read_merges(folder / "merges.txt", tokenizer.vocab_, vocab_file);

  SpecialTokens specials;
  tokenizer.model_max_length_ = kDefaultMaxLength;
  const std::filesystem::path config_file = folder / "tokenizer_config.json";
  if (std::filesystem::exists(config_file)) {
    const JsonConfig config = read_json_config(config_file);
    specials.override_from(config);
    if (config.has("model_max_length")) {
      const auto length = config.require<std::int64_t>("model_max_length");
      require(length >= 2 && length <= 1'000'000, "model_max_length is out of range",
              {.file = config_file.string(), .field = "model_max_length", .value = std::to_string(length),
               .expected = "an integer in [2, 1000000]"});
      tokenizer.model_max_length_ = static_cast<std::size_t>(length);
    }
  }
  // transformers applies special_tokens_map.json after the constructor, so it wins.
  const std::filesystem::path map_file = folder / "special_tokens_map.json";
  if (std::filesystem::exists(map_file)) specials.override_from(read_json_config(map_file));

  auto special_id = [&](const std::string& token, const std::string& field) {
    const auto found = tokenizer.vocab_.find(token);
    require(found != tokenizer.vocab_.end(), "vocabulary lacks a special token",
            {.file = vocab_file.string(), .field = field, .value = token, .expected = "an entry for it"});
    return found->second;
  };
  tokenizer.bos_id_ = special_id(specials.bos, "bos_token");
  tokenizer.eos_id_ = special_id(specials.eos, "eos_token");
  tokenizer.unk_id_ = special_id(specials.unk, "unk_token");
  tokenizer.pad_id_ = special_id(specials.pad, "pad_token");
  std::vector<std::string> never_split = {specials.bos, specials.eos, specials.unk, specials.pad};
  for (const std::string& token : specials.additional) {
    special_id(token, "additional_special_tokens");
    never_split.push_back(token);
  }
  for (const std::string& token : never_split) {
    require(!token.empty(), "special token is empty", {.field = "special tokens", .expected = "a non-empty string"});
    std::u32string decoded = decode_utf8(token);
    bool known = false;
    for (const std::u32string& existing : tokenizer.special_tokens_) known = known || existing == decoded;
    if (!known) tokenizer.special_tokens_.push_back(std::move(decoded));
  }
  return tokenizer;
}

std::int64_t ClipTokenizer::token_id(const std::string& token) const {
  const auto found = vocab_.find(token);
  return found == vocab_.end() ? unk_id_ : found->second;
}

std::vector<std::string> ClipTokenizer::bpe(const std::vector<std::string>& start) const {
  std::vector<std::string> word = start;
  while (word.size() > 1) {
    std::size_t best_rank = std::numeric_limits<std::size_t>::max();
    std::size_t best = 0;
    for (std::size_t k = 0; k + 1 < word.size(); ++k) {
      const auto found = merge_ranks_.find(merge_key(word[k], word[k + 1]));
      if (found != merge_ranks_.end() && found->second < best_rank) {
        best_rank = found->second;
        best = k;
      }
    }
    if (best_rank == std::numeric_limits<std::size_t>::max()) break;
    const std::string first = word[best];
    const std::string second = word[best + 1];
    std::vector<std::string> merged;
    merged.reserve(word.size());
    for (std::size_t k = 0; k < word.size();) {  // every occurrence, left to right, as transformers does
      if (k + 1 < word.size() && word[k] == first && word[k + 1] == second) {
        merged.push_back(first + second);
        k += 2;
      } else {
        merged.push_back(word[k]);
        k += 1;
      }
    }
    word = std::move(merged);
  }
  return word;
}

void ClipTokenizer::encode_piece(const std::u32string& piece, ClipEncoding& out) const {
  const std::string text = encode_utf8(piece);
  out.pieces.push_back({.text = text, .first = out.ids.size(), .count = 0});
  // transformers' BPE cache starts out holding these two, so they map to themselves (no "</w>").
  if (text == "<|startoftext|>" || text == "<|endoftext|>") {
    out.ids.push_back(token_id(text));
  } else {
    std::vector<std::string> symbols;
    symbols.reserve(text.size());
    for (char byte : text) symbols.push_back(byte_symbols()[static_cast<std::uint8_t>(byte)]);
    symbols.back() += kEndOfWord;
    for (const std::string& token : bpe(symbols)) out.ids.push_back(token_id(token));
  }
  out.pieces.back().count = out.ids.size() - out.pieces.back().first;
}

void ClipTokenizer::encode_chunk(const std::u32string& chunk, ClipEncoding& out) const {
  // The regex never matches across a space, so scanning each word alone equals scanning the joined text.
  for (const std::u32string& word : basic_tokenize(chunk)) {
    std::size_t at = 0;
    while (at < word.size()) {
      const std::size_t length = piece_length(word, at);
      if (length == 0) {
        ++at;
        continue;
      }
      encode_piece(word.substr(at, length), out);
      at += length;
    }
  }
}

ClipEncoding ClipTokenizer::encode_with_pieces(std::string_view text) const {
  const std::u32string decoded = decode_utf8(text);
  ClipEncoding out;
  // Special tokens are cut out of the raw text first, longest match at the leftmost position (transformers'
  // added-token trie); the text between them is cleaned and tokenized on its own.
  std::size_t chunk_start = 0;
  std::size_t at = 0;
  while (at < decoded.size()) {
    const std::u32string* special = nullptr;
    for (const std::u32string& candidate : special_tokens_) {
      if (decoded.compare(at, candidate.size(), candidate) == 0 && (special == nullptr || candidate.size() > special->size())) {
        special = &candidate;
      }
    }
    if (special == nullptr) {
      ++at;
      continue;
    }
    encode_chunk(decoded.substr(chunk_start, at - chunk_start), out);
    const std::string token = encode_utf8(*special);
    out.pieces.push_back({.text = token, .first = out.ids.size(), .count = 1});
    out.ids.push_back(token_id(token));
    at += special->size();
    chunk_start = at;
  }
  encode_chunk(decoded.substr(chunk_start), out);
  return out;
}

std::vector<std::int64_t> ClipTokenizer::encode(std::string_view text) const { return encode_with_pieces(text).ids; }

std::vector<std::int64_t> ClipTokenizer::encode_padded(std::string_view text, std::size_t max_length) const {
  require(max_length >= 2, "max_length leaves no room for BOS and EOS",
          {.field = "max_length", .value = std::to_string(max_length), .expected = "at least 2"});
  std::vector<std::int64_t> content = encode(text);
  if (content.size() > max_length - 2) content.resize(max_length - 2);
  std::vector<std::int64_t> ids;
  ids.reserve(max_length);
  ids.push_back(bos_id_);
  ids.insert(ids.end(), content.begin(), content.end());
  ids.push_back(eos_id_);
  ids.resize(max_length, pad_id_);
  return ids;
}

std::vector<std::size_t> ClipTokenizer::word_positions(std::string_view text, std::string_view word,
                                                       std::size_t max_length) const {
  require(max_length >= 2, "max_length leaves no room for BOS and EOS",
          {.field = "max_length", .value = std::to_string(max_length), .expected = "at least 2"});
  const std::vector<ClipPiece> wanted = encode_with_pieces(word).pieces;
  require(!wanted.empty(), "the word has no tokens", {.field = "word", .value = std::string(word),
                                                      .expected = "a word with letters, digits or punctuation"});
  const std::vector<ClipPiece> pieces = encode_with_pieces(text).pieces;
  std::vector<std::size_t> positions;
  for (std::size_t start = 0; start + wanted.size() <= pieces.size(); ++start) {
    bool equal = true;
    for (std::size_t k = 0; k < wanted.size() && equal; ++k) equal = pieces[start + k].text == wanted[k].text;
    if (!equal) continue;
    for (std::size_t k = 0; k < wanted.size(); ++k) {
      const ClipPiece& piece = pieces[start + k];
      for (std::size_t token = piece.first; token < piece.first + piece.count; ++token) {
        if (token < max_length - 2) positions.push_back(token + 1);  // + 1 for BOS
      }
    }
  }
  std::sort(positions.begin(), positions.end());  // overlapping occurrences ("a a" in "a a a") share tokens
  positions.erase(std::unique(positions.begin(), positions.end()), positions.end());
  return positions;
}

}  // namespace genzi::nn
