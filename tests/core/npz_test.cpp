#include <gtest/gtest.h>
#include <zip.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "genzi/core/error.h"
#include "genzi/core/npy.h"
#include "fuzz_inputs.h"
#include "test_paths.h"

namespace genzi {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::uint8_t> npy_member(std::string_view header, std::string_view payload) {
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out += payload;
  return {out.begin(), out.end()};
}

// Writes a zip with libzip directly, so the tests control member names, contents and compression.
fs::path make_zip(const fs::path& path, const std::vector<std::pair<std::string, std::vector<std::uint8_t>>>& members,
                  bool deflate) {
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  EXPECT_NE(zip, nullptr);
  for (const auto& [name, bytes] : members) {
    zip_source_t* source = zip_source_buffer(zip, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(zip, name.c_str(), source, 0);
    EXPECT_GE(index, 0);
    zip_set_file_compression(zip, static_cast<zip_uint64_t>(index), deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  EXPECT_EQ(zip_close(zip), 0);
  return path;
}

std::vector<std::int32_t> compression_methods(const fs::path& path) {
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_RDONLY, &code);
  std::vector<std::int32_t> methods;
  for (zip_int64_t i = 0; i < zip_get_num_entries(zip, 0); ++i) {
    zip_stat_t st;
    zip_stat_index(zip, static_cast<zip_uint64_t>(i), 0, &st);
    methods.push_back(st.comp_method);
  }
  zip_discard(zip);
  return methods;
}

Error npz_error(const std::vector<std::uint8_t>& bytes) {
  try {
    parse_npz(bytes, "bad.npz");
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "parse_npz accepted a malformed archive";
  return Error("none");
}

TEST(Npz, WritesAndReadsStoredAndDeflatedMembers) {
  const auto dir = test::scratch_dir("npz-roundtrip");
  std::vector<double> big(3000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<double>(i % 7);
  NpzArchive archive;
  archive["weights"] = NdArray::from_doubles({1000, 3}, big);
  archive["faces"] = NdArray::from_ints({2, 3}, std::vector<std::int64_t>{0, 1, 2, 2, 3, 4294967295}, DType::u32);
  archive["flag"] = NdArray::from_ints({}, std::vector<std::int64_t>{1}, DType::boolean);
  archive["empty"] = NdArray::from_floats({0, 3}, std::vector<float>{});
  for (const bool compress : {true, false}) {
    const auto path = dir / (compress ? "deflated.npz" : "stored.npz");
    write_npz(path, archive, compress);
    const auto methods = compression_methods(path);
    ASSERT_EQ(methods.size(), archive.size());
    for (const auto m : methods) EXPECT_EQ(m, compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE);
    std::vector<std::string> skipped = {"stale"};
    const NpzArchive back = read_npz(path, &skipped);
    EXPECT_TRUE(skipped.empty());
    ASSERT_EQ(back.size(), archive.size());
    for (const auto& [key, array] : archive) {
      ASSERT_TRUE(back.contains(key)) << key;
      EXPECT_EQ(back.at(key).dtype, array.dtype) << key;
      EXPECT_EQ(back.at(key).shape, array.shape) << key;
      EXPECT_EQ(back.at(key).bytes, array.bytes) << key;
    }
  }
  EXPECT_LT(fs::file_size(dir / "deflated.npz"), fs::file_size(dir / "stored.npz"));
}

TEST(Npz, SkipsPickledAndNonArrayMembersAndNamesThem) {
  const auto dir = test::scratch_dir("npz-pickle");
  const std::string f8(reinterpret_cast<const char*>(std::vector<double>{1.0, 2.0}.data()), 16);
  // Protocol-2 pickle of {'pelvis': 0}, as np.save writes an object array.
  const std::string pickle("\x80\x02}q\x00X\x06\x00\x00\x00pelvisq\x01K\x00s.", 21);
  for (const bool deflate : {false, true}) {
    const auto path = make_zip(dir / "objects.npz",
                               {{"a.npy", npy_member("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }\n", f8)},
                                {"joint2num.npy", npy_member("{'descr': '|O', 'fortran_order': False, 'shape': (), }\n", pickle)},
                                {"notes.txt", std::vector<std::uint8_t>{'h', 'i'}},
                                // np.savez(gender='female'): a 6-character UCS-4 string.
                                {"gender.npy", npy_member("{'descr': '<U6', 'fortran_order': False, 'shape': (), }\n",
                                                          std::string("f\0\0\0e\0\0\0m\0\0\0a\0\0\0l\0\0\0e\0\0\0", 24))},
                                {"folder/", {}}},
                               deflate);
    std::vector<std::string> skipped;
    testing::internal::CaptureStderr();
    const NpzArchive archive = read_npz(path, &skipped);
    const std::string warning = testing::internal::GetCapturedStderr();
    EXPECT_NE(warning.find("joint2num.npy, notes.txt, gender.npy"), std::string::npos) << warning;
    EXPECT_NE(warning.find(path.string()), std::string::npos) << warning;
    ASSERT_EQ(archive.size(), 1u);
    EXPECT_EQ(archive.at("a").to_doubles(), (std::vector<double>{1.0, 2.0}));
    EXPECT_EQ(skipped, (std::vector<std::string>{"joint2num.npy", "notes.txt", "gender.npy"}));
  }
}

// Files written by numpy itself (tests/oracle/make_format_fixtures.py): SMPL-X's key names, dtypes and
// layout at toy sizes, with Fortran-order float64, uint32 faces and pickled dict members.
TEST(Npz, ReadsNumpyWrittenSmplxLikeArchives) {
  for (const char* name : {"smplx_like_deflated.npz", "smplx_like_stored.npz"}) {
    std::vector<std::string> skipped;
    const NpzArchive a = read_npz(test::source_dir() / "tests/data/core" / name, &skipped);
    EXPECT_EQ(skipped, (std::vector<std::string>{"joint2num.npy", "part2num.npy"})) << name;
    ASSERT_EQ(a.size(), 5u) << name;
    const NdArray& v = a.at("v_template");
    ASSERT_EQ(v.dtype, DType::f64);
    ASSERT_EQ(v.shape, (std::vector<std::int64_t>{5, 3}));
    for (std::int64_t i = 0; i < 15; ++i) EXPECT_EQ(v.as_double(i), 0.25 * static_cast<double>(i) - 1.0);
    const NdArray& s = a.at("shapedirs");
    ASSERT_EQ(s.shape, (std::vector<std::int64_t>{5, 3, 2}));
    for (std::int64_t i = 0; i < 30; ++i) EXPECT_EQ(s.as_double(i), static_cast<double>(i) / 8.0);
    EXPECT_EQ(a.at("f").dtype, DType::u32);
    EXPECT_EQ(a.at("f").to_ints(), (std::vector<std::int64_t>{0, 1, 2, 2, 3, 4}));
    EXPECT_EQ(a.at("kintree_table").as_int(0), 4294967295);
    EXPECT_EQ(a.at("hands_meanl").dtype, DType::f32);
    EXPECT_FLOAT_EQ(a.at("hands_meanl").to_floats().back(), 1.0f);
  }
}

TEST(Npz, MalformedArchivesNameFileAndField) {
  const auto dir = test::scratch_dir("npz-bad");
  EXPECT_EQ(npz_error({}).context().field, "zip");
  EXPECT_EQ(npz_error(std::vector<std::uint8_t>(100, 'x')).context().field, "zip");

  const std::string f8(24, '\0');
  const auto good = read_bytes(make_zip(dir / "good.npz",
                                        {{"a.npy", npy_member("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }\n", f8)},
                                         {"b.npy", npy_member("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }\n", f8)}},
                                        true));
  EXPECT_NO_THROW(parse_npz(good, "good.npz"));
  std::vector<std::uint8_t> truncated(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
  EXPECT_EQ(npz_error(truncated).context().file, "bad.npz");

  // Renaming b.npy to a.npy in both the local header and the central directory leaves a valid zip
  // (the CRC covers only the data) with two members of the same name.
  std::vector<std::uint8_t> duplicate = good;
  const std::string b = "b.npy";
  for (auto it = duplicate.begin(); (it = std::search(it, duplicate.end(), b.begin(), b.end())) != duplicate.end();) *it = 'a';
  const Error dup = npz_error(duplicate);
  EXPECT_EQ(dup.context().field, "zip") << dup.what();
  EXPECT_NE(std::string(dup.what()).find("same name"), std::string::npos) << dup.what();

  // A bad member is named as archive:member, with the .npy field.
  const auto bad_member = read_bytes(make_zip(dir / "member.npz",
                                              {{"betas.npy", npy_member("{'descr': '>f8', 'fortran_order': False, 'shape': (3,), }\n", f8)}},
                                              false));
  const Error e = npz_error(bad_member);
  EXPECT_EQ(e.context().file, "bad.npz:betas.npy");
  EXPECT_EQ(e.context().field, "descr");
  const auto short_member = read_bytes(make_zip(dir / "short.npz",
                                                {{"x.npy", npy_member("{'descr': '<f8', 'fortran_order': False, 'shape': (4,), }\n", f8)}},
                                                true));
  EXPECT_EQ(npz_error(short_member).context().field, "shape");
  // A deflated member whose directory entries claim 10 MB from a few dozen compressed bytes: more than
  // deflate can expand, so it is rejected before anything is allocated.
  std::vector<std::uint8_t> bomb = read_bytes(make_zip(dir / "bomb.npz",
                                                       {{"x.npy", npy_member("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }\n", f8)}},
                                                       true));
  const auto patch_size = [&](std::string_view signature, std::size_t offset) {
    const auto at = std::search(bomb.begin(), bomb.end(), signature.begin(), signature.end());
    ASSERT_NE(at, bomb.end());
    const std::uint32_t claimed = 10'000'000;
    std::memcpy(&*(at + static_cast<std::ptrdiff_t>(offset)), &claimed, 4);
  };
  patch_size(std::string_view("PK\x03\x04", 4), 22);  // local header: uncompressed size
  patch_size(std::string_view("PK\x01\x02", 4), 24);  // central directory: uncompressed size
  const Error bomb_error = npz_error(bomb);
  EXPECT_EQ(bomb_error.context().field, "size") << bomb_error.what();
  EXPECT_EQ(bomb_error.context().file, "bad.npz:x.npy") << bomb_error.what();
  const auto not_npy = read_bytes(make_zip(dir / "junk.npz", {{"x.npy", std::vector<std::uint8_t>(40, 'j')}}, false));
  EXPECT_EQ(npz_error(not_npy).context().field, "magic");
  EXPECT_THROW(read_npz(dir / "missing.npz"), Error);
}

TEST(Npz, FuzzCorpusAndRegressionsParseOrFailCleanly) {
  test::replay_fuzz_inputs("parse_npz", [](std::span<const std::uint8_t> bytes, const std::string& origin) { parse_npz(bytes, origin); });
}

}  // namespace
}  // namespace genzi
