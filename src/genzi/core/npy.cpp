// .npy (NumPy format versions 1.0, 2.0 and 3.0). The header is a Python dict literal, e.g.
//   {'descr': '<f8', 'fortran_order': False, 'shape': (10475, 3), }
// parsed here by a small recursive-descent reader for exactly the literal forms numpy writes.
#include <algorithm>
#include <cstring>
#include <map>
#include <string_view>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/mapped_file.h"
#include "genzi/core/npy_format.h"

namespace genzi {
namespace npy_format {
namespace {

constexpr std::string_view magic = "\x93NUMPY";

std::string snippet(std::string_view text) {
  constexpr std::size_t max = 24;
  std::string out(text.substr(0, max));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return "'" + out + (text.size() > max ? "...'" : "'");
}

// One dict value: the literal kinds a numpy header can hold.
struct Value {
  enum class Kind { string, boolean, integer, tuple } kind = Kind::string;
  std::string text;
  bool flag = false;
  std::int64_t number = 0;
  std::vector<std::int64_t> items;
};

class DictParser {
 public:
  DictParser(std::string_view text, const std::string& origin) : text_(text), origin_(origin) {}

  std::map<std::string, Value> parse() {
    std::map<std::string, Value> dict;
    skip_space();
    expect('{', "header", "a dict literal starting with '{'");
    while (true) {
      skip_space();
      if (peek() == '}') break;
      if (peek() != '\'' && peek() != '"') fail("header", "dict key is not a quoted string", "a key such as 'descr'");
      std::string key = parse_string("header");
      skip_space();
      expect(':', key, "':' after the key");
      Value value = parse_value(key);
      if (!dict.emplace(key, std::move(value)).second) fail(key, "key appears twice in the header", "each key once");
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() == '}') break;
      fail("header", "expected ',' or '}' in the dict", "',' or '}'");
    }
    ++pos_;
    skip_space();
    if (pos_ != text_.size()) fail("header", "unexpected text after the dict", "only spaces and a newline");
    return dict;
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message, const std::string& expected) const {
    throw Error(message, {.file = origin_, .field = field, .value = pos_ < text_.size() ? snippet(text_.substr(pos_)) : "end of header",
                          .expected = expected});
  }

  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }

  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r')) ++pos_;
  }

  void expect(char c, const std::string& field, const std::string& expected) {
    if (peek() != c) fail(field, std::string("expected '") + c + "'", expected);
    ++pos_;
  }

  std::string parse_string(const std::string& field) {
    const char quote = text_[pos_++];
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail(field, "unterminated string", std::string("a closing ") + quote);
      const char c = text_[pos_++];
      if (c == quote) return out;
      if (c == '\\') {
        const char escaped = peek();
        if (escaped != '\\' && escaped != '\'' && escaped != '"') fail(field, "unsupported escape in string", "\\\\, \\' or \\\"");
        ++pos_;
        out += escaped;
      } else {
        out += c;
      }
    }
  }

  std::int64_t parse_integer(const std::string& field) {
    const bool negative = peek() == '-';
    if (negative) ++pos_;
    if (peek() < '0' || peek() > '9') fail(field, "expected an integer", "decimal digits");
    std::int64_t value = 0;
    while (peek() >= '0' && peek() <= '9') {
      const int digit = peek() - '0';
      if (__builtin_mul_overflow(value, 10, &value) || __builtin_add_overflow(value, digit, &value)) {
        fail(field, "integer is too large", "a value below 2^63");
      }
      ++pos_;
    }
    if (peek() == 'L' || peek() == 'l') ++pos_;  // Python 2 longs, as old numpy wrote them: (10475L, 3L)
    return negative ? -value : value;
  }

  Value parse_value(const std::string& key) {
    skip_space();
    Value v;
    const char c = peek();
    if (c == '\'' || c == '"') {
      v.kind = Value::Kind::string;
      v.text = parse_string(key);
    } else if (text_.substr(pos_, 4) == "True" || text_.substr(pos_, 5) == "False") {
      v.kind = Value::Kind::boolean;
      v.flag = c == 'T';
      pos_ += v.flag ? 4 : 5;
    } else if (c == '(') {
      v.kind = Value::Kind::tuple;
      ++pos_;
      skip_space();
      bool trailing_comma = false;
      while (peek() != ')') {
        v.items.push_back(parse_integer(key));
        skip_space();
        trailing_comma = false;
        if (peek() == ',') {
          ++pos_;
          trailing_comma = true;
          skip_space();
        } else if (peek() != ')') {
          fail(key, "expected ',' or ')' in the tuple", "a tuple of integers such as (3, 4)");
        }
      }
      ++pos_;
      // In Python "(3)" is the integer 3, not a tuple.
      if (v.items.size() == 1 && !trailing_comma) fail(key, "a one-element tuple needs a trailing comma", "(3,)");
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind = Value::Kind::integer;
      v.number = parse_integer(key);
    } else {
      fail(key, "unsupported value in the header", "a string, True/False, an integer or a tuple of integers");
    }
    return v;
  }

  std::string_view text_;
  const std::string& origin_;
  std::size_t pos_ = 0;
};

struct ParsedDescr {
  bool is_object = false;
  DType dtype = DType::f32;
};

ParsedDescr parse_descr(const std::string& descr, const std::string& origin) {
  const auto fail = [&](const std::string& message, const std::string& expected) -> ParsedDescr {
    throw Error(message, {.file = origin, .field = "descr", .value = "'" + descr + "'", .expected = expected});
  };
  if (descr == "?") return {false, DType::boolean};
  std::string_view rest = descr;
  if (!rest.empty() && (rest[0] == '<' || rest[0] == '|' || rest[0] == '=')) {
    rest.remove_prefix(1);  // '=' is native order, and every platform genzi runs on is little-endian
  } else if (!rest.empty() && rest[0] == '>') {
    return fail("big-endian arrays are not supported", "little-endian data ('<', '|' or '=')");
  }
  if (rest == "O" || rest == "O4" || rest == "O8") return {true, DType::f32};
  // Fixed-width strings ('<U6', '|S8'): numpy's savez writes a Python str this way (e.g. a 'gender' entry).
  // They hold no numbers, so they are treated like object members: skipped in archives, refused alone.
  if (rest.size() >= 2 && (rest[0] == 'U' || rest[0] == 'S') &&
      rest.find_first_not_of("0123456789", 1) == std::string_view::npos) {
    return {true, DType::f32};
  }
  static const std::map<std::string_view, DType> types = {
      {"f2", DType::f16}, {"f4", DType::f32}, {"f8", DType::f64}, {"i1", DType::i8},  {"i2", DType::i16},
      {"i4", DType::i32}, {"i8", DType::i64}, {"u1", DType::u8},  {"u2", DType::u16}, {"u4", DType::u32},
      {"u8", DType::u64}, {"b1", DType::boolean}};
  const auto it = types.find(rest);
  if (it == types.end()) return fail("unsupported dtype", "one of f2 f4 f8 i1 i2 i4 i8 u1 u2 u4 u8 b1, e.g. '<f4'");
  return {false, it->second};
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? ", " : "") + std::to_string(shape[i]);
  return out + (shape.size() == 1 ? ",)" : ")");
}

std::uint32_t read_le(std::span<const std::uint8_t> bytes, std::size_t offset, std::size_t width) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < width; ++i) value |= std::uint32_t(bytes[offset + i]) << (8 * i);
  return value;
}

// out (cols x rows) = transpose of in (rows x cols), for elements of `Size` bytes (0: `size` at run
// time). Tiled so that both sides stay in cache; a plain loop strides through memory on one side.
template <std::size_t Size>
void transpose_2d(const std::uint8_t* in, std::uint8_t* out, std::size_t rows, std::size_t cols, std::size_t size) {
  const std::size_t elem = Size != 0 ? Size : size;
  constexpr std::size_t tile = 32;
  for (std::size_t r0 = 0; r0 < rows; r0 += tile) {
    const std::size_t r1 = std::min(rows, r0 + tile);
    for (std::size_t c0 = 0; c0 < cols; c0 += tile) {
      const std::size_t c1 = std::min(cols, c0 + tile);
      for (std::size_t r = r0; r < r1; ++r)
        for (std::size_t c = c0; c < c1; ++c) std::memcpy(out + (c * rows + r) * elem, in + (r * cols + c) * elem, elem);
    }
  }
}

void transpose_2d(const std::uint8_t* in, std::uint8_t* out, std::size_t rows, std::size_t cols, std::size_t size) {
  switch (size) {
    case 1: return transpose_2d<1>(in, out, rows, cols, size);
    case 2: return transpose_2d<2>(in, out, rows, cols, size);
    case 4: return transpose_2d<4>(in, out, rows, cols, size);
    case 8: return transpose_2d<8>(in, out, rows, cols, size);
    default: return transpose_2d<0>(in, out, rows, cols, size);
  }
}

// Fortran order of shape (d0..dn) is C order of (dn..d0). Split off the last axis L: one 2-d transpose
// of (L x rest) makes each run of L elements contiguous, and what is left is the same problem for
// (d0..dn-1) with runs of L elements as the unit. `shape` holds no 1s and at least two dimensions.
// The passes alternate between `out` and one scratch buffer, arranged so that the last lands in `out`.
void fortran_to_c(const std::uint8_t* in, std::uint8_t* out, std::vector<std::size_t> shape, std::size_t size) {
  std::size_t total = 1;
  for (const std::size_t d : shape) total *= d;
  const std::size_t passes = shape.size() - 1;
  std::vector<std::uint8_t> scratch(passes > 1 ? total * size : 0);
  const std::uint8_t* source = in;
  for (std::size_t pass = 0; pass < passes; ++pass) {
    std::uint8_t* target = (passes - 1 - pass) % 2 == 0 ? out : scratch.data();
    const std::size_t last = shape.back();
    transpose_2d(source, target, last, total / last, size);
    size *= last;
    total /= last;
    shape.pop_back();
    source = target;
  }
}

}  // namespace

std::size_t header_size(std::span<const std::uint8_t> prefix, const std::string& origin) {
  if (prefix.size() < magic.size() + 2 || std::memcmp(prefix.data(), magic.data(), magic.size()) != 0) {
    throw Error("not a .npy file", {.file = origin, .field = "magic", .expected = "the bytes \\x93NUMPY and a version"});
  }
  const int major = prefix[6], minor = prefix[7];
  if ((major != 1 && major != 2 && major != 3) || minor != 0) {
    throw Error("unsupported .npy format version", {.file = origin, .field = "version",
                                                    .value = std::to_string(major) + "." + std::to_string(minor),
                                                    .expected = "1.0, 2.0 or 3.0"});
  }
  const std::size_t width = major == 1 ? 2 : 4;
  if (prefix.size() < 8 + width) {
    throw Error("file ends inside the header length", {.file = origin, .field = "header length",
                                                       .value = std::to_string(prefix.size()) + " bytes"});
  }
  return 8 + width + read_le(prefix, 8, width);
}

Header parse_header(std::span<const std::uint8_t> bytes, const std::string& origin) {
  Header h;
  h.data_offset = header_size(bytes.first(std::min(bytes.size(), max_preamble_size)), origin);
  if (h.data_offset > bytes.size()) {
    throw Error("header length runs past the end of the file", {.file = origin, .field = "header length",
                                                                .value = std::to_string(h.data_offset) + " bytes",
                                                                .expected = "at most " + std::to_string(bytes.size())});
  }
  const std::size_t text_begin = bytes[6] == 1 ? 10 : 12;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()) + text_begin, h.data_offset - text_begin);
  std::map<std::string, Value> dict = DictParser(text, origin).parse();

  for (const auto& [key, value] : dict) {
    if (key != "descr" && key != "fortran_order" && key != "shape") {
      throw Error("unexpected key in the header", {.file = origin, .field = key,
                                                   .expected = "only 'descr', 'fortran_order' and 'shape'"});
    }
  }
  const auto get = [&](const char* key, Value::Kind kind, const char* expected) -> const Value& {
    const auto it = dict.find(key);
    if (it == dict.end()) throw Error("missing key in the header", {.file = origin, .field = key, .expected = expected});
    if (it->second.kind != kind) throw Error("wrong type in the header", {.file = origin, .field = key, .expected = expected});
    return it->second;
  };
  const ParsedDescr descr = parse_descr(get("descr", Value::Kind::string, "a dtype string such as '<f4'").text, origin);
  h.is_object = descr.is_object;
  h.dtype = descr.dtype;
  h.fortran_order = get("fortran_order", Value::Kind::boolean, "True or False").flag;
  h.shape = get("shape", Value::Kind::tuple, "a tuple of integers such as (3,) or ()").items;
  if (!h.is_object) {
    const auto size = checked_byte_size(h.dtype, h.shape);
    if (!size) {
      throw Error("shape has a negative dimension or is too large", {.file = origin, .field = "shape",
                                                                    .value = shape_text(h.shape),
                                                                    .expected = "non-negative dimensions whose product fits int64"});
    }
    h.data_size = *size;
  }
  return h;
}

bool is_c_order(const Header& header) {
  std::size_t non_unit_dims = 0;
  for (const std::int64_t d : header.shape) non_unit_dims += d != 1;
  return !header.fortran_order || non_unit_dims <= 1;  // with at most one axis longer than 1 both orders agree
}

NdArray decode(const Header& header, std::span<const std::uint8_t> payload) {
  NdArray array;
  array.dtype = header.dtype;
  array.shape = header.shape;
  if (is_c_order(header) || payload.empty()) {
    array.bytes.assign(payload.begin(), payload.end());
    return array;
  }
  array.bytes.resize(payload.size());
  std::vector<std::size_t> squeezed;  // axes of length 1 do not change the element order
  for (const std::int64_t d : header.shape) {
    if (d != 1) squeezed.push_back(static_cast<std::size_t>(d));
  }
  fortran_to_c(payload.data(), array.bytes.data(), std::move(squeezed), dtype_size(header.dtype));
  return array;
}

}  // namespace npy_format

NdArray parse_npy(std::span<const std::uint8_t> file_bytes, const std::string& origin) {
  const npy_format::Header h = npy_format::parse_header(file_bytes, origin);
  if (h.is_object) {
    throw Error("non-numeric arrays (pickled Python objects or strings) are not supported",
                {.file = origin, .field = "descr", .expected = "a numeric or bool dtype"});
  }
  const std::uint64_t available = file_bytes.size() - h.data_offset;
  if (available != h.data_size) {
    throw Error(available < h.data_size ? "file is truncated: the data is shorter than the shape needs"
                                        : "file has more data than the shape needs",
                {.file = origin, .field = "shape", .value = std::to_string(available) + " data bytes",
                 .expected = std::to_string(h.data_size) + " bytes for " + npy_format::shape_text(h.shape) + " " +
                             dtype_name(h.dtype)});
  }
  return npy_format::decode(h, file_bytes.subspan(h.data_offset));
}

namespace {

// A .npy file image: the header dict for `descr` and `shape`, padded as numpy pads it, then `payload`.
std::vector<std::uint8_t> npy_file(const std::string& descr, const std::vector<std::int64_t>& shape,
                                   std::span<const std::uint8_t> payload) {
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + npy_format::shape_text(shape) + ", }";
  // numpy pads with spaces and a final newline so that the data starts on a 64-byte boundary. Version
  // 1.0 stores the header length in 16 bits; only a header longer than that (rank in the thousands)
  // needs 2.0.
  const auto padded = [&](std::size_t preamble) { return header.size() + 1 + (64 - (preamble + header.size() + 1) % 64) % 64; };
  const bool v1 = padded(10) <= 65535;
  const std::size_t preamble = v1 ? 10 : 12;
  header.resize(padded(preamble) - 1, ' ');
  header += '\n';

  std::vector<std::uint8_t> out(preamble + header.size() + payload.size());
  std::memcpy(out.data(), npy_format::magic.data(), npy_format::magic.size());
  out[6] = v1 ? 1 : 2;
  out[7] = 0;
  for (std::size_t i = 0; i < preamble - 8; ++i) out[8 + i] = static_cast<std::uint8_t>(header.size() >> (8 * i));
  std::memcpy(out.data() + preamble, header.data(), header.size());
  if (!payload.empty()) std::memcpy(out.data() + preamble + header.size(), payload.data(), payload.size());
  return out;
}

}  // namespace

std::vector<std::uint8_t> serialize_npy(const NdArray& array) {
  static const std::map<DType, const char*> descr = {
      {DType::f16, "<f2"}, {DType::f32, "<f4"}, {DType::f64, "<f8"}, {DType::i8, "|i1"},  {DType::i16, "<i2"},
      {DType::i32, "<i4"}, {DType::i64, "<i8"}, {DType::u8, "|u1"},  {DType::u16, "<u2"}, {DType::u32, "<u4"},
      {DType::u64, "<u8"}, {DType::boolean, "|b1"}};
  const auto it = descr.find(array.dtype);
  if (it == descr.end()) {
    throw Error("dtype has no .npy representation", {.field = "dtype", .value = dtype_name(array.dtype),
                                                     .expected = "any dtype but bf16"});
  }
  const auto size = checked_byte_size(array.dtype, array.shape);
  if (!size || *size != array.bytes.size()) {
    throw Error("array bytes do not match its shape", {.field = "shape", .value = std::to_string(array.bytes.size()) + " bytes"});
  }
  return npy_file(it->second, array.shape, array.bytes);
}

std::vector<std::uint8_t> serialize_npy_string(const std::string& text, const std::string& field) {
  for (const unsigned char c : text) {
    if (c >= 0x80) throw Error("only ASCII text can be stored", {.field = field, .value = text, .expected = "ASCII"});
  }
  const std::size_t chars = std::max<std::size_t>(text.size(), 1);
  std::vector<std::uint8_t> utf32(chars * 4, 0);  // UTF-32LE code units
  for (std::size_t i = 0; i < text.size(); ++i) utf32[4 * i] = static_cast<std::uint8_t>(text[i]);
  return npy_file("<U" + std::to_string(chars), {}, utf32);
}

NdArray read_npy(const std::filesystem::path& path) {
  const MappedFile file(path);
  return parse_npy(file.bytes(), path.string());
}

void write_npy(const std::filesystem::path& path, const NdArray& array) {
  const std::vector<std::uint8_t> bytes = serialize_npy(array);
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace genzi
