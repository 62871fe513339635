#include "genzi/core/npy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "genzi/core/error.h"
#include "fuzz_inputs.h"
#include "test_paths.h"

namespace genzi {
namespace {

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

// A .npy image built by hand: magic, version, header length, header text, payload.
std::vector<std::uint8_t> npy_bytes(std::string_view header, std::span<const std::uint8_t> payload, int major = 1) {
  std::vector<std::uint8_t> out = bytes_of("\x93NUMPY");
  out.push_back(static_cast<std::uint8_t>(major));
  out.push_back(0);
  const std::size_t width = major == 1 ? 2 : 4;
  for (std::size_t i = 0; i < width; ++i) out.push_back(static_cast<std::uint8_t>(header.size() >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

template <class T>
std::vector<std::uint8_t> raw(const std::vector<T>& values) {
  std::vector<std::uint8_t> out(values.size() * sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), values.data(), out.size());
  return out;
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

Error parse_error(const std::vector<std::uint8_t>& bytes) {
  try {
    parse_npy(bytes, "bad.npy");
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "parse_npy accepted a malformed file";
  return Error("none");
}

constexpr DType all_npy_dtypes[] = {DType::f32, DType::f64, DType::i8,  DType::i16, DType::i32,     DType::i64,
                                    DType::u8,  DType::u16, DType::u32, DType::u64, DType::boolean, DType::f16};

TEST(Npy, RoundTripsEveryDtypeAndShapeThroughFiles) {
  const auto dir = test::scratch_dir("npy-roundtrip");
  for (const DType dtype : all_npy_dtypes) {
    for (const std::vector<std::int64_t>& shape : {std::vector<std::int64_t>{2, 3}, {}, {0, 4}, {5}}) {
      std::vector<std::int64_t> values;
      std::int64_t n = 1;
      for (const auto d : shape) n *= d;
      const bool is_signed = dtype == DType::i8 || dtype == DType::i16 || dtype == DType::i32 || dtype == DType::i64 ||
                             dtype == DType::f32 || dtype == DType::f64 || dtype == DType::f16;
      for (std::int64_t i = 0; i < n; ++i) values.push_back(dtype == DType::boolean ? i % 2 : (is_signed ? 3 * i - 4 : 7 * i + 1));
      const NdArray a = NdArray::from_ints(shape, values, dtype);
      const auto path = dir / (std::string(dtype_name(dtype)) + "-" + std::to_string(shape.size()) + ".npy");
      write_npy(path, a);
      const std::vector<std::uint8_t> file = read_bytes(path);
      ASSERT_EQ(file, serialize_npy(a));
      // numpy aligns the data to 64 bytes and ends the header with a newline.
      const std::size_t data_offset = 10 + (file[8] | (file[9] << 8));
      EXPECT_EQ(data_offset % 64, 0u);
      EXPECT_EQ(file[data_offset - 1], '\n');
      const NdArray b = read_npy(path);
      EXPECT_EQ(b.dtype, dtype);
      EXPECT_EQ(b.shape, shape);
      EXPECT_EQ(b.bytes, a.bytes);
      EXPECT_EQ(b.to_ints(), values) << dtype_name(dtype);
    }
  }
}

TEST(Npy, HeaderMatchesNumpyByteForByte) {
  // np.save(f, np.arange(3, dtype='<f4')) writes exactly this header (numpy 1.24).
  const NdArray a = NdArray::from_floats({3}, std::vector<float>{0, 1, 2});
  const auto bytes = serialize_npy(a);
  const std::string header(bytes.begin() + 10, bytes.begin() + 128);
  EXPECT_EQ(header, "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }" + std::string(60, ' ') + "\n");
  EXPECT_EQ(bytes.size(), 128u + 12u);
  const NdArray scalar = NdArray::from_doubles({}, std::vector<double>{2.5});
  const auto scalar_bytes = serialize_npy(scalar);
  const std::string scalar_header = "{'descr': '<f8', 'fortran_order': False, 'shape': (), }";
  EXPECT_EQ(std::string(scalar_bytes.begin() + 10, scalar_bytes.begin() + 10 + static_cast<std::ptrdiff_t>(scalar_header.size())), scalar_header);
}

TEST(Npy, TransposesFortranOrderOnRead) {
  // value(i, j, k) = 100 i + 10 j + k, stored with i varying fastest.
  const std::int64_t d0 = 2, d1 = 3, d2 = 4;
  std::vector<std::int32_t> fortran;
  for (std::int64_t k = 0; k < d2; ++k)
    for (std::int64_t j = 0; j < d1; ++j)
      for (std::int64_t i = 0; i < d0; ++i) fortran.push_back(static_cast<std::int32_t>(100 * i + 10 * j + k));
  for (const int version : {1, 2, 3}) {
    const NdArray a = parse_npy(npy_bytes("{'descr': '<i4', 'fortran_order': True, 'shape': (2, 3, 4), }\n", raw(fortran), version), "f.npy");
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{2, 3, 4}));
    for (std::int64_t i = 0; i < d0; ++i)
      for (std::int64_t j = 0; j < d1; ++j)
        for (std::int64_t k = 0; k < d2; ++k) ASSERT_EQ(a.as_int((i * d1 + j) * d2 + k), 100 * i + 10 * j + k);
  }
  // Larger shapes cross the transpose tiles; axes of length 1 must not change the order.
  for (const std::vector<std::int64_t>& shape : {std::vector<std::int64_t>{37, 1, 45, 3}, {70, 33}, {3, 2, 5, 7, 1}}) {
    std::vector<std::int64_t> strides(shape.size());  // C strides
    std::int64_t n = 1;
    for (std::size_t k = shape.size(); k-- > 0;) {
      strides[k] = n;
      n *= shape[k];
    }
    std::vector<std::int64_t> wide;  // in Fortran order, each element holding its C index
    std::vector<std::uint8_t> narrow;
    std::vector<std::int64_t> index(shape.size(), 0);
    for (std::int64_t f = 0; f < n; ++f) {
      std::int64_t c = 0;
      for (std::size_t k = 0; k < shape.size(); ++k) c += index[k] * strides[k];
      wide.push_back(c);
      narrow.push_back(static_cast<std::uint8_t>(c));
      for (std::size_t k = 0; k < shape.size() && ++index[k] == shape[k]; ++k) index[k] = 0;
    }
    std::string dims;
    for (const auto d : shape) dims += std::to_string(d) + ", ";
    const NdArray w = parse_npy(npy_bytes("{'descr': '<i8', 'fortran_order': True, 'shape': (" + dims + "), }", raw(wide)), "w.npy");
    const NdArray u = parse_npy(npy_bytes("{'descr': '|u1', 'fortran_order': True, 'shape': (" + dims + "), }", narrow), "u.npy");
    for (std::int64_t i = 0; i < n; ++i) {
      ASSERT_EQ(w.as_int(i), i) << dims;
      ASSERT_EQ(u.as_int(i), i % 256) << dims;
    }
  }
  // numpy's own output (tests/oracle/make_format_fixtures.py): np.asfortranarray(np.arange(24.).reshape(2, 3, 4) * 0.5).
  const NdArray n = read_npy(test::source_dir() / "tests/data/core/numpy_fortran_f8.npy");
  ASSERT_EQ(n.dtype, DType::f64);
  ASSERT_EQ(n.shape, (std::vector<std::int64_t>{2, 3, 4}));
  for (std::int64_t i = 0; i < 24; ++i) EXPECT_EQ(n.as_double(i), 0.5 * static_cast<double>(i));
}

TEST(Npy, AcceptsEveryHeaderSpellingNumpyCanRead) {
  const auto payload = raw(std::vector<double>{1.5, -2.0, 3.25});
  for (const char* header : {
           "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }",
           "{'shape': (3,), 'fortran_order': False, 'descr': '<f8'}",
           "{ \"descr\" : \"=f8\" ,'fortran_order':False,'shape':( 3 , ) }\n",
           "{'descr': 'f8', 'fortran_order': False, 'shape': (3L,)}  \n",
           "{'descr': '<f8', 'fortran_order': True, 'shape': (1, 3, 1),}",
       }) {
    const NdArray a = parse_npy(npy_bytes(header, payload), "ok.npy");
    EXPECT_EQ(a.dtype, DType::f64) << header;
    EXPECT_EQ(a.to_doubles(), (std::vector<double>{1.5, -2.0, 3.25})) << header;
  }
  const NdArray b = parse_npy(npy_bytes("{'descr': '|b1', 'fortran_order': False, 'shape': (2,), }", bytes_of(std::string_view("\x01\x00", 2))), "b.npy");
  EXPECT_EQ(b.dtype, DType::boolean);
  EXPECT_EQ(b.to_ints(), (std::vector<std::int64_t>{1, 0}));
}

TEST(Npy, MalformedFilesNameTheField) {
  const auto f8 = raw(std::vector<double>{1, 2, 3});
  struct Case {
    std::vector<std::uint8_t> bytes;
    const char* field;
    const char* says;
  };
  const std::vector<Case> cases = {
      {bytes_of(""), "magic", "not a .npy"},
      {bytes_of("PK\x03\x04 not numpy at all"), "magic", "not a .npy"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }", f8, 4), "version", "version"},
      {bytes_of(std::string_view("\x93NUMPY\x01\x00\x10", 9)), "header length", "header length"},
      {bytes_of(std::string_view("\x93NUMPY\x01\x00\xff\x00{'descr'", 17)), "header length", "past the end"},
      {npy_bytes("{'descr': '>f8', 'fortran_order': False, 'shape': (3,), }", f8), "descr", "big-endian"},
      {npy_bytes("{'descr': '<c16', 'fortran_order': False, 'shape': (3,), }", f8), "descr", "unsupported dtype"},
      {npy_bytes("{'descr': '|O', 'fortran_order': False, 'shape': (), }", bytes_of("\x80\x02N.")), "descr", "object"},
      {npy_bytes("{'descr': [('x', '<f8')], 'fortran_order': False, 'shape': (3,), }", f8), "descr", "unsupported value"},
      {npy_bytes("{'descr': 5, 'fortran_order': False, 'shape': (3,), }", f8), "descr", "wrong type"},
      {npy_bytes("{'fortran_order': False, 'shape': (3,), }", f8), "descr", "missing"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': 0, 'shape': (3,), }", f8), "fortran_order", "wrong type"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3), }", f8), "shape", "trailing comma"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (-3,), }", f8), "shape", "negative"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296), }", f8), "shape", "too large"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999,), }", f8), "shape", "too large"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }", f8), "shape", "truncated"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }", f8), "shape", "more data"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), 'extra': 1}", f8), "extra", "unexpected key"},
      {npy_bytes("{'descr': '<f8', 'descr': '<f4', 'fortran_order': False, 'shape': (3,)}", f8), "descr", "twice"},
      {npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), } junk", f8), "header", "after the dict"},
      {npy_bytes("{'descr': '<f8", f8), "descr", "unterminated"},
      {npy_bytes("['descr', '<f8']", f8), "header", "expected '{'"},
  };
  for (const Case& c : cases) {
    const Error e = parse_error(c.bytes);
    EXPECT_EQ(e.context().file, "bad.npy") << e.what();
    EXPECT_EQ(e.context().field, c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
  }
}

TEST(NdArray, ConvertsHalfPrecisionAndChecksRanges) {
  const std::vector<std::int64_t> values = {-3, 0, 1, 2048, 65504};
  const NdArray h = NdArray::from_ints({5}, values, DType::f16);
  EXPECT_EQ(h.bytes[2 * 1], 0x00);  // 0.0
  EXPECT_EQ(h.bytes[2 * 2 + 1], 0x3c);  // 1.0 = 0x3c00
  EXPECT_EQ(h.to_ints(), values);
  const NdArray bf = NdArray::from_ints({3}, std::vector<std::int64_t>{1, -2, 257}, DType::bf16);
  EXPECT_EQ(bf.to_doubles(), (std::vector<double>{1.0, -2.0, 256.0}));  // bf16 keeps 8 significant bits: 257 rounds to even
  // Half subnormals and rounding: 0x0001 is 2^-24, 0x3555 is 0.333251953125.
  NdArray sub;
  sub.dtype = DType::f16;
  sub.shape = {2};
  sub.bytes = {0x01, 0x00, 0x55, 0x35};
  EXPECT_EQ(sub.as_double(0), std::ldexp(1.0, -24));
  EXPECT_EQ(sub.as_double(1), 0.333251953125);

  EXPECT_THROW(NdArray::from_ints({1}, std::vector<std::int64_t>{256}, DType::u8), Error);
  EXPECT_THROW(NdArray::from_ints({1}, std::vector<std::int64_t>{-1}, DType::u32), Error);
  EXPECT_THROW(NdArray::from_ints({1}, std::vector<std::int64_t>{2}, DType::boolean), Error);
  EXPECT_THROW(NdArray::from_floats({2, 2}, std::vector<float>{1, 2, 3}), Error);
  const NdArray f = NdArray::from_doubles({2}, std::vector<double>{-2.75, std::nan("")});
  EXPECT_EQ(f.as_int(0), -2);
  EXPECT_THROW(f.as_int(1), Error);
  EXPECT_THROW(f.as_double(2), Error);
  EXPECT_THROW(f.as_double(-1), Error);
  NdArray short_bytes = f;
  short_bytes.bytes.resize(8);
  EXPECT_THROW(short_bytes.as_double(0), Error);
  NdArray big;
  big.dtype = DType::u64;
  big.shape = {1};
  big.bytes.assign(8, 0xff);
  EXPECT_EQ(big.as_double(0), 18446744073709551615.0);
  EXPECT_THROW(big.as_int(0), Error);
  EXPECT_EQ(checked_byte_size(DType::f32, std::vector<std::int64_t>{0, std::int64_t(1) << 40}), 0u);
  EXPECT_FALSE(checked_byte_size(DType::f32, std::vector<std::int64_t>{std::int64_t(1) << 40, std::int64_t(1) << 40}));
  NdArray bad;
  bad.dtype = DType::bf16;
  bad.shape = {1};
  bad.bytes = {0, 0};
  EXPECT_THROW(serialize_npy(bad), Error);
}

// Seeds must parse; inputs that once crashed the fuzzer must now fail cleanly or parse.
TEST(Npy, FuzzCorpusAndRegressionsParseOrFailCleanly) {
  test::replay_fuzz_inputs("parse_npy", [](std::span<const std::uint8_t> bytes, const std::string& origin) { parse_npy(bytes, origin); });
}

}  // namespace
}  // namespace genzi
