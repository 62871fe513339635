#include "genzi/core/safetensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "fuzz_inputs.h"
#include "test_paths.h"

namespace genzi {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A safetensors image built from the spec: u64 LE header length, header text, data buffer.
std::vector<std::uint8_t> st_bytes(std::string_view header, std::string_view data) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(std::uint64_t(header.size()) >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

Error header_error(const std::vector<std::uint8_t>& bytes) {
  try {
    parse_safetensors_header(bytes, "bad.safetensors");
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "parse_safetensors_header accepted a malformed file";
  return Error("none");
}

TEST(Safetensors, WritesAndReadsEveryDtypeAligned) {
  const auto dir = test::scratch_dir("st-roundtrip");
  std::map<std::string, NdArray> tensors;
  const DType dtypes[] = {DType::f32, DType::f64, DType::i8,  DType::i16, DType::i32,     DType::i64, DType::u8,
                          DType::u16, DType::u32, DType::u64, DType::boolean, DType::f16, DType::bf16};
  for (const DType d : dtypes) {
    const std::string name = std::string("t.") + dtype_name(d);
    tensors[name] = NdArray::from_ints({3}, std::vector<std::int64_t>{0, 1, 1}, d);
  }
  tensors["scalar"] = NdArray::from_doubles({}, std::vector<double>{-0.5});
  tensors["empty"] = NdArray::from_floats({2, 0}, std::vector<float>{});
  tensors["odd"] = NdArray::from_ints({5}, std::vector<std::int64_t>{1, 2, 3, 4, 5}, DType::u8);
  const std::map<std::string, std::string> metadata = {{"format", "pt"}, {"note", "genzi test"}};
  const auto path = dir / "all.safetensors";
  write_safetensors(path, tensors, metadata);

  const SafetensorsFile file(path);
  EXPECT_EQ(file.header().metadata, metadata);
  EXPECT_EQ(file.header().data_offset % 8, 0u);
  ASSERT_EQ(file.header().entries.size(), tensors.size());
  for (const auto& [name, array] : tensors) {
    const SafetensorsEntry* e = file.find(name);
    ASSERT_NE(e, nullptr) << name;
    EXPECT_EQ(e->dtype, array.dtype) << name;
    EXPECT_EQ(e->shape, array.shape) << name;
    EXPECT_EQ(e->begin % dtype_size(e->dtype), 0u) << name << " is misaligned";
    const auto bytes = file.bytes(*e);
    EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), array.bytes) << name;
  }
  EXPECT_EQ(file.find("absent"), nullptr);
  // The header is padded with spaces to a multiple of 8.
  const auto raw = read_bytes(path);
  EXPECT_EQ(raw[file.header().data_offset - 1], ' ');

  tensors["bad"] = NdArray{DType::f32, {2}, {0, 0, 0}};
  EXPECT_THROW(write_safetensors(dir / "bad.safetensors", tensors), Error);
  EXPECT_FALSE(fs::exists(dir / "bad.safetensors"));
}

// A file as another writer may produce it: a header length that is not a multiple of 8, __metadata__, keys in
// any order, trailing-space padding, and tensor data that is therefore not aligned in the file.
TEST(Safetensors, ReadsHandWrittenFileWithUnalignedHeader) {
  const std::string header =
      R"({"position_ids":{"dtype":"I64","shape":[1,2],"data_offsets":[0,16]},"__metadata__":{"format":"pt"},)"
      R"("w":{"dtype":"F16","shape":[3],"data_offsets":[16,22]},"s":{"dtype":"F32","shape":[],"data_offsets":[22,26]}}  )";
  ASSERT_NE(header.size() % 8, 0u);
  std::string data;
  for (const std::int64_t v : {7, -1}) data.append(reinterpret_cast<const char*>(&v), 8);
  data += std::string("\x00\x3c\x00\xc0\x00\x7c", 6);  // f16 1.0, -2.0, inf
  const float s = 0.125f;
  data.append(reinterpret_cast<const char*>(&s), 4);
  const auto dir = test::scratch_dir("st-hand");
  const auto bytes = st_bytes(header, data);
  write_file_atomically(dir / "hand.safetensors", std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));

  const SafetensorsFile file(dir / "hand.safetensors");
  EXPECT_EQ(file.header().data_offset, 8 + header.size());
  EXPECT_EQ(file.header().metadata.at("format"), "pt");
  ASSERT_EQ(file.header().entries.size(), 3u);
  EXPECT_EQ(file.header().entries[0].name, "position_ids");  // sorted by offset
  EXPECT_EQ(file.header().entries[2].name, "s");
  const SafetensorsEntry& ids = *file.find("position_ids");
  EXPECT_EQ(ids.dtype, DType::i64);
  EXPECT_EQ(ids.shape, (std::vector<std::int64_t>{1, 2}));
  const auto ids_bytes = file.bytes(ids);
  const NdArray ids_array{ids.dtype, ids.shape, {ids_bytes.begin(), ids_bytes.end()}};
  EXPECT_EQ(ids_array.to_ints(), (std::vector<std::int64_t>{7, -1}));
  const SafetensorsEntry& w = *file.find("w");
  const auto w_bytes = file.bytes(w);
  const NdArray w_array{w.dtype, w.shape, {w_bytes.begin(), w_bytes.end()}};
  EXPECT_EQ(w_array.as_double(0), 1.0);
  EXPECT_EQ(w_array.as_double(1), -2.0);
  EXPECT_TRUE(std::isinf(w_array.as_double(2)));
  const SafetensorsEntry& sc = *file.find("s");
  EXPECT_TRUE(sc.shape.empty());
  const auto sc_bytes = file.bytes(sc);
  EXPECT_EQ((NdArray{sc.dtype, sc.shape, {sc_bytes.begin(), sc_bytes.end()}}.as_double(0)), 0.125);
}

TEST(Safetensors, MalformedHeadersNameTheField) {
  const std::string one_f32(4, '\0');
  const auto entry = [](const std::string& name, const std::string& body) { return "\"" + name + "\":{" + body + "}"; };
  struct Case {
    std::vector<std::uint8_t> bytes;
    std::string field;
    const char* says;
  };
  std::vector<std::uint8_t> huge_length(16, 0);
  huge_length[4] = 1;  // N = 2^32
  std::vector<std::uint8_t> past_eof = st_bytes("{}", "");
  past_eof[0] = 40;
  std::string deep = "{\"a\":" + std::string(100, '[') + std::string(100, ']') + "}";
  const std::vector<Case> cases = {
      {{1, 2, 3}, "header length", "too short"},
      {huge_length, "header length", "implausibly large"},
      {past_eof, "header length", "past the end"},
      {st_bytes("  {}", ""), "header", "starting with '{'"},
      {st_bytes("{\"a\": ", ""), "header", "not valid JSON"},
      {st_bytes(deep, ""), "header", "nested too deeply"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[0,4])") + "," +
                    entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[4,8])") + "}",
                one_f32 + one_f32),
       "x", "twice"},
      {st_bytes("{" + entry("x", R"("dtype":"F33","shape":[1],"data_offsets":[0,4])") + "}", one_f32), "x.dtype", "unknown dtype"},
      {st_bytes("{" + entry("x", R"("dtype":"F8_E4M3","shape":[4],"data_offsets":[0,4])") + "}", one_f32), "x.dtype", "not supported"},
      {st_bytes("{" + entry("x", R"("dtype":7,"shape":[1],"data_offsets":[0,4])") + "}", one_f32), "x.dtype", "not a string"},
      {st_bytes("{" + entry("x", R"("shape":[1],"data_offsets":[0,4])") + "}", one_f32), "x.dtype", "lacks"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[-1],"data_offsets":[0,4])") + "}", one_f32), "x.shape", "non-negative"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1.5],"data_offsets":[0,4])") + "}", one_f32), "x.shape", "non-negative"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":"1","data_offsets":[0,4])") + "}", one_f32), "x.shape", "not a list"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,4])") + "}", one_f32),
       "x.shape", "too large"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[2],"data_offsets":[0,4])") + "}", one_f32), "x.data_offsets", "do not match"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[4,0])") + "}", one_f32), "x.data_offsets", "begin <= end"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[0,4,8])") + "}", one_f32), "x.data_offsets", "[begin, end]"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[0,4])") + "," +
                    entry("y", R"("dtype":"F32","shape":[1],"data_offsets":[2,6])") + "}",
                one_f32 + one_f32),
       "y.data_offsets", "overlaps 'x'"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[4,8])") + "}", one_f32 + one_f32),
       "x.data_offsets", "hole"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[0,4])") + "}", one_f32 + one_f32),
       "data_offsets", "do not cover"},
      {st_bytes("{" + entry("x", R"("dtype":"F32","shape":[2],"data_offsets":[0,8])") + "}", one_f32), "x.data_offsets", "past the end"},
      {st_bytes("{\"x\": 3}", ""), "x", "not an object"},
      {st_bytes(R"({"__metadata__":{"format":1}})", ""), "__metadata__.format", "not a string"},
      {st_bytes(R"({"__metadata__":[]})", ""), "__metadata__", "not an object"},
  };
  for (const Case& c : cases) {
    const Error e = header_error(c.bytes);
    EXPECT_EQ(e.context().file, "bad.safetensors") << e.what();
    EXPECT_EQ(e.context().field, c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
  }
  // Valid edge cases: empty header, null metadata, zero-size tensors anywhere.
  EXPECT_NO_THROW(parse_safetensors_header(st_bytes("{}", ""), "ok"));
  EXPECT_NO_THROW(parse_safetensors_header(st_bytes(R"({"__metadata__":null})", ""), "ok"));
  const auto zero = parse_safetensors_header(
      st_bytes("{" + entry("z", R"("dtype":"F32","shape":[0,5],"data_offsets":[4,4])") + "," +
                   entry("x", R"("dtype":"F32","shape":[1],"data_offsets":[0,4])") + "}",
               one_f32),
      "ok");
  EXPECT_EQ(zero.entries.size(), 2u);

  const auto dir = test::scratch_dir("st-files");
  write_file_atomically(dir / "empty.safetensors", "");
  try {
    SafetensorsFile file(dir / "empty.safetensors");
    ADD_FAILURE() << "opened an empty file";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, (dir / "empty.safetensors").string());
    EXPECT_EQ(e.context().field, "header length");
  }
  EXPECT_THROW(SafetensorsFile(dir / "missing.safetensors"), Error);
}

TEST(Safetensors, FuzzCorpusAndRegressionsParseOrFailCleanly) {
  test::replay_fuzz_inputs("safetensors_header", [](std::span<const std::uint8_t> bytes, const std::string& origin) { parse_safetensors_header(bytes, origin); });
}

}  // namespace
}  // namespace genzi
