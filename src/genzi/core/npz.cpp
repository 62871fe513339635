// .npz: a zip of .npy members (np.savez stores them, np.savez_compressed deflates them), via libzip.
// Members are streamed: the .npy header is read first, so pickled members are skipped unread, and a
// payload's memory is committed only as far as the archive can back it (see read_member).
#include <zip.h>

#include <algorithm>
#include <memory>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/core/mapped_file.h"
#include "genzi/core/npy_format.h"

namespace genzi {
namespace {

// Deflate cannot expand data by more than about 1032:1; a member that claims more is lying, and
// trusting its size would let a tiny hostile file allocate gigabytes.
constexpr std::uint64_t max_deflate_ratio = 1100;

struct ArchiveCloser {
  void operator()(zip_t* archive) const { zip_discard(archive); }
};
struct MemberCloser {
  void operator()(zip_file_t* member) const { zip_fclose(member); }
};
using Archive = std::unique_ptr<zip_t, ArchiveCloser>;
using Member = std::unique_ptr<zip_file_t, MemberCloser>;

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Archive open_archive(std::span<const std::uint8_t> bytes, const std::string& origin) {
  // The smallest zip is a bare end-of-central-directory record (22 bytes); libzip would treat an
  // empty buffer as a new, empty archive.
  if (bytes.size() < 22) {
    throw Error("file is too short to be a zip archive", {.file = origin, .field = "zip",
                                                          .value = std::to_string(bytes.size()) + " bytes"});
  }
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  if (source == nullptr) {
    const std::string message = zip_error_strerror(&error);
    zip_error_fini(&error);
    throw Error("cannot read zip archive", {.file = origin, .field = "zip", .value = message});
  }
  zip_t* archive = zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error);
  if (archive == nullptr) {
    zip_source_free(source);
    const bool duplicate = zip_error_code_zip(&error) == ZIP_ER_EXISTS;
    const std::string message = zip_error_strerror(&error);
    zip_error_fini(&error);
    throw Error(duplicate ? "archive holds two members with the same name" : "not a valid zip archive",
                {.file = origin, .field = "zip", .value = message, .expected = duplicate ? "unique member names" : ""});
  }
  zip_error_fini(&error);
  return Archive(archive);
}

void read_exact(zip_file_t* member, std::uint8_t* out, std::uint64_t size, const std::string& origin) {
  std::uint64_t done = 0;
  while (done < size) {
    const zip_int64_t n = zip_fread(member, out + done, size - done);
    if (n < 0) throw Error("cannot decompress member", {.file = origin, .field = "data", .value = zip_file_strerror(member)});
    if (n == 0) {
      throw Error("member is truncated", {.file = origin, .field = "data", .value = std::to_string(done) + " bytes",
                                          .expected = std::to_string(size) + " bytes"});
    }
    done += static_cast<std::uint64_t>(n);
  }
}

struct MemberInfo {
  std::string name;
  std::uint64_t size = 0;       // uncompressed, as the directory claims
  std::uint64_t comp_size = 0;  // bytes in the archive
  bool stored = false;
};

MemberInfo stat_member(zip_t* archive, zip_uint64_t index, std::size_t archive_size, const std::string& origin) {
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(archive, index, 0, &st) != 0 || !(st.valid & ZIP_STAT_NAME)) {
    throw Error("cannot read zip directory entry", {.file = origin, .field = "entry " + std::to_string(index),
                                                    .value = zip_strerror(archive)});
  }
  MemberInfo info{st.name, st.size, st.comp_size, st.comp_method == ZIP_CM_STORE};
  const std::string where = origin + ":" + info.name;
  constexpr zip_uint64_t needed = ZIP_STAT_SIZE | ZIP_STAT_COMP_SIZE | ZIP_STAT_COMP_METHOD | ZIP_STAT_ENCRYPTION_METHOD;
  if ((st.valid & needed) != needed) throw Error("zip entry lacks its sizes or method", {.file = where, .field = "zip entry"});
  if (st.encryption_method != ZIP_EM_NONE) {
    throw Error("encrypted members are not supported", {.file = where, .field = "encryption", .expected = "no encryption"});
  }
  if (st.comp_method != ZIP_CM_STORE && st.comp_method != ZIP_CM_DEFLATE) {
    throw Error("unsupported compression method", {.file = where, .field = "compression",
                                                   .value = std::to_string(st.comp_method), .expected = "stored or deflated"});
  }
  const std::uint64_t max_size = st.comp_method == ZIP_CM_STORE ? st.comp_size : st.comp_size * max_deflate_ratio + 1024;
  if (st.comp_size > archive_size || st.size > max_size) {
    throw Error("member sizes are impossible for this archive", {.file = where, .field = "size",
                                                                 .value = std::to_string(st.size) + " bytes from " +
                                                                          std::to_string(st.comp_size) + " compressed"});
  }
  return info;
}

// Reads one member; returns false (and reads no payload) for an object array.
bool read_member(zip_t* archive, zip_uint64_t index, const MemberInfo& info, const std::string& where, NdArray& out) {
  Member member(zip_fopen_index(archive, index, 0));
  if (!member) throw Error("cannot open member", {.file = where, .field = "zip entry", .value = zip_strerror(archive)});

  std::vector<std::uint8_t> head(std::min<std::uint64_t>(info.size, npy_format::max_preamble_size));
  read_exact(member.get(), head.data(), head.size(), where);
  const std::size_t header_size = npy_format::header_size(head, where);
  if (header_size > info.size) {
    throw Error("header length runs past the end of the member", {.file = where, .field = "header length",
                                                                  .value = std::to_string(header_size) + " bytes",
                                                                  .expected = "at most " + std::to_string(info.size)});
  }
  const std::size_t prefix_read = head.size();
  if (header_size > prefix_read) {
    head.resize(header_size);
    read_exact(member.get(), head.data() + prefix_read, header_size - prefix_read, where);
  }
  const npy_format::Header header = npy_format::parse_header(head, where);
  if (header.is_object) return false;

  const std::uint64_t available = info.size - header_size;
  if (available != header.data_size) {
    throw Error("member data does not match its shape", {.file = where, .field = "shape",
                                                         .value = std::to_string(available) + " data bytes",
                                                         .expected = std::to_string(header.data_size) + " bytes"});
  }
  // A header shorter than the preamble read means the first payload bytes are already in `head`.
  std::vector<std::uint8_t> payload(head.begin() + static_cast<std::ptrdiff_t>(header_size), head.end());
  // A stored member's bytes are in the archive, so its size is safe to allocate. A deflated one may
  // claim up to ~1000x its compressed size; memory grows only as data really inflates, so a false
  // claim fails as truncated instead of allocating what it claims.
  payload.reserve(info.stored ? header.data_size : std::min<std::uint64_t>(header.data_size, 8 * info.comp_size + (1u << 20)));
  constexpr std::size_t chunk = std::size_t(16) << 20;
  while (payload.size() < header.data_size) {
    const std::size_t done = payload.size();
    const std::size_t n = std::min<std::uint64_t>(header.data_size - done, chunk);
    payload.resize(done + n);
    read_exact(member.get(), payload.data() + done, n, where);
  }
  std::uint8_t extra = 0;
  const zip_int64_t more = zip_fread(member.get(), &extra, 1);
  if (more != 0) {
    throw Error(more < 0 ? "cannot decompress member" : "member has more data than its size says",
                {.file = where, .field = "data", .value = more < 0 ? zip_file_strerror(member.get()) : ""});
  }
  if (npy_format::is_c_order(header)) {
    out.dtype = header.dtype;
    out.shape = header.shape;
    out.bytes = std::move(payload);
  } else {
    out = npy_format::decode(header, payload);
  }
  return true;
}

}  // namespace

NpzArchive parse_npz(std::span<const std::uint8_t> file_bytes, const std::string& origin, std::vector<std::string>* skipped) {
  const Archive archive = open_archive(file_bytes, origin);
  const zip_int64_t count = zip_get_num_entries(archive.get(), 0);
  NpzArchive result;
  std::vector<std::string> skipped_names;
  for (zip_int64_t i = 0; i < count; ++i) {
    const auto index = static_cast<zip_uint64_t>(i);
    const MemberInfo info = stat_member(archive.get(), index, file_bytes.size(), origin);
    if (ends_with(info.name, "/")) continue;  // a folder entry holds nothing
    if (!ends_with(info.name, ".npy")) {
      skipped_names.push_back(info.name);
      continue;
    }
    NdArray array;
    if (read_member(archive.get(), index, info, origin + ":" + info.name, array)) {
      // libzip refuses archives with duplicate names, so every key is new.
      result.emplace(info.name.substr(0, info.name.size() - 4), std::move(array));
    } else {
      skipped_names.push_back(info.name);
    }
  }
  if (!skipped_names.empty()) {
    std::string list;
    for (const auto& name : skipped_names) list += (list.empty() ? "" : ", ") + name;
    log::warn(origin + ": skipped members that hold no numeric array (pickled objects, strings or non-.npy files): " + list);
  }
  if (skipped != nullptr) *skipped = std::move(skipped_names);
  return result;
}

NpzArchive read_npz(const std::filesystem::path& path, std::vector<std::string>* skipped) {
  const MappedFile file(path);
  return parse_npz(file.bytes(), path.string(), skipped);
}

void write_npz(const std::filesystem::path& path, const NpzArchive& archive, bool compress) {
  // libzip reads the buffers only in zip_close, so they must all live until then.
  std::vector<std::vector<std::uint8_t>> members;
  members.reserve(archive.size());
  for (const auto& [key, array] : archive) {
    try {
      members.push_back(serialize_npy(array));
    } catch (const Error& e) {
      ErrorContext context = e.context();
      context.file = path.string();
      context.field = key + (context.field.empty() ? "" : "." + context.field);
      throw Error(e.message(), context);
    }
  }
  NpzMembers named;
  std::size_t i = 0;
  for (const auto& [key, array] : archive) named.emplace_back(key, std::move(members[i++]));
  write_npz_members(path, named, compress);
}

void write_npz_members(const std::filesystem::path& path, const NpzMembers& members, bool compress) {
  write_atomically(path, [&](const std::filesystem::path& temp) {
    int code = 0;
    zip_t* raw = zip_open(temp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
    if (raw == nullptr) {
      zip_error_t error;
      zip_error_init_with_code(&error, code);
      const std::string message = zip_error_strerror(&error);
      zip_error_fini(&error);
      throw Error("cannot create zip archive", {.file = path.string(), .value = message});
    }
    Archive out(raw);
    const auto fail = [&](const std::string& field) {
      throw Error("cannot write zip archive", {.file = path.string(), .field = field, .value = zip_strerror(out.get())});
    };
    for (const auto& [key, bytes] : members) {
      if (key.empty()) throw Error("npz member names must not be empty", {.file = path.string(), .field = "name"});
      zip_source_t* source = zip_source_buffer(out.get(), bytes.data(), bytes.size(), 0);
      if (source == nullptr) fail(key);
      const zip_int64_t index = zip_file_add(out.get(), (key + ".npy").c_str(), source, ZIP_FL_ENC_UTF_8);
      if (index < 0) {
        zip_source_free(source);
        fail(key);
      }
      if (zip_set_file_compression(out.get(), static_cast<zip_uint64_t>(index), compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0) != 0) {
        fail(key);
      }
      // A fixed member date (1980-01-01 00:00, the zip epoch, as numpy's savez writes) so the same arrays give
      // the same file bytes; libzip would stamp the current time.
      if (zip_file_set_dostime(out.get(), static_cast<zip_uint64_t>(index), 0, 0x21, 0) != 0) fail(key);
    }
    if (zip_close(out.get()) != 0) fail("zip");
    (void)out.release();  // zip_close freed it
  });
}

}  // namespace genzi
