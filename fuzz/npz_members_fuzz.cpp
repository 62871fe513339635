// parse_npz on archives that are valid zips built from the input, so mutations reach the member
// handling (.npy headers, pickled members, sizes) instead of dying on zip CRCs. The input is a list of
// records: [flags u8: bit 0 = deflate, bit 1 = append ".npy"] [name length u8] [name] [data length
// u16 LE] [data]. parse_npz (fuzzed raw by fuzz_parse_npz) must return or throw genzi::Error.
#include <zip.h>

#include <string>
#include <vector>

#include "fuzz_common.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"

namespace {

struct Record {
  std::string name;
  std::vector<std::uint8_t> data;
  bool deflate = false;
};

std::vector<Record> split(const std::uint8_t* data, std::size_t size) {
  std::vector<Record> records;
  std::size_t pos = 0;
  while (pos + 2 <= size && records.size() < 8) {
    Record r;
    const std::uint8_t flags = data[pos];
    const std::size_t name_length = std::min<std::size_t>(data[pos + 1], size - pos - 2);
    pos += 2;
    r.name.assign(reinterpret_cast<const char*>(data + pos), name_length);
    pos += name_length;
    if (r.name.empty() || r.name.find('\0') != std::string::npos) r.name = "m" + std::to_string(records.size());
    if (flags & 2) r.name += ".npy";
    r.deflate = flags & 1;
    std::size_t data_length = 0;
    if (pos + 2 <= size) data_length = data[pos] | (data[pos + 1] << 8);
    pos = std::min(pos + 2, size);
    data_length = std::min(data_length, size - pos);
    r.data.assign(data + pos, data + pos + data_length);
    pos += data_length;
    records.push_back(std::move(r));
  }
  return records;
}

// The zip libzip writes for the records, or empty when libzip refuses them (e.g. duplicate names).
std::vector<std::uint8_t> build_zip(const std::vector<Record>& records) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  zip_error_fini(&error);
  if (buffer == nullptr) return {};
  zip_source_keep(buffer);
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, nullptr);
  if (archive == nullptr) {
    zip_source_free(buffer);
    zip_source_free(buffer);
    return {};
  }
  for (const Record& r : records) {
    zip_source_t* member = zip_source_buffer(archive, r.data.data(), r.data.size(), 0);
    const zip_int64_t index = member ? zip_file_add(archive, r.name.c_str(), member, 0) : -1;
    if (index < 0) {
      if (member) zip_source_free(member);
      continue;
    }
    zip_set_file_compression(archive, static_cast<zip_uint64_t>(index), r.deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  std::vector<std::uint8_t> bytes;
  if (zip_close(archive) != 0) {
    zip_discard(archive);
  } else if (zip_source_open(buffer) == 0) {
    zip_source_seek(buffer, 0, SEEK_END);
    const zip_int64_t length = zip_source_tell(buffer);
    zip_source_seek(buffer, 0, SEEK_SET);
    if (length > 0) {
      bytes.resize(static_cast<std::size_t>(length));
      if (zip_source_read(buffer, bytes.data(), bytes.size()) != length) bytes.clear();
    }
    zip_source_close(buffer);
  }
  zip_source_free(buffer);
  return bytes;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  genzi::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> zip = build_zip(split(data, size));
  if (zip.empty()) return 0;
  try {
    std::vector<std::string> skipped;
    const genzi::NpzArchive archive = genzi::parse_npz(zip, "fuzz.npz", &skipped);
    for (const auto& [name, array] : archive) {
      if (array.bytes.size() != static_cast<std::size_t>(array.numel()) * genzi::dtype_size(array.dtype)) __builtin_trap();
    }
  } catch (const genzi::Error&) {
  }
  return 0;
}
