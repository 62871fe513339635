// safetensors: an 8-byte little-endian header length N, N bytes of JSON, then the raw tensor bytes.
#include "genzi/core/safetensors.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/mapped_file.h"

namespace genzi {
namespace {

using nlohmann::json;

// The reference reader's limit; it also bounds the JSON parser's memory on hostile input.
constexpr std::uint64_t max_header_length = 100'000'000;
// Root object (depth 0) > entry or __metadata__ object (1) > shape / data_offsets array (2) > numbers (3).
constexpr int max_json_depth = 3;
constexpr std::string_view metadata_key = "__metadata__";

struct DTypeName {
  const char* name;
  DType dtype;
};
constexpr DTypeName dtype_names[] = {
    {"BOOL", DType::boolean}, {"U8", DType::u8},   {"I8", DType::i8},   {"I16", DType::i16}, {"U16", DType::u16},
    {"F16", DType::f16},      {"BF16", DType::bf16}, {"I32", DType::i32}, {"U32", DType::u32}, {"F32", DType::f32},
    {"F64", DType::f64},      {"I64", DType::i64}, {"U64", DType::u64}};
// In the format, but without a genzi type (and the sub-byte ones have no whole-byte size).
constexpr const char* unsupported_dtypes[] = {"C64",        "F8_E4M3",     "F8_E5M2", "F8_E8M0", "F8_E4M3FNUZ",
                                              "F8_E5M2FNUZ", "F4",          "F6_E2M3", "F6_E3M2"};

const char* safetensors_name(DType dtype) {
  for (const auto& d : dtype_names) {
    if (d.dtype == dtype) return d.name;
  }
  return "?";
}

DType parse_dtype(const json& value, const std::string& origin, const std::string& field) {
  if (!value.is_string()) throw Error("dtype is not a string", {.file = origin, .field = field, .value = value.dump(), .expected = "e.g. \"F32\""});
  const std::string& name = value.get_ref<const std::string&>();
  for (const auto& d : dtype_names) {
    if (name == d.name) return d.dtype;
  }
  const bool known = std::any_of(std::begin(unsupported_dtypes), std::end(unsupported_dtypes),
                                 [&](const char* u) { return name == u; });
  throw Error(known ? "dtype is not supported by genzi" : "unknown dtype",
              {.file = origin, .field = field, .value = name,
               .expected = "one of BOOL U8 I8 I16 U16 F16 BF16 I32 U32 F32 F64 I64 U64"});
}

std::vector<std::uint64_t> parse_unsigned_list(const json& value, const std::string& origin, const std::string& field,
                                               const char* expected) {
  if (!value.is_array()) throw Error("not a list", {.file = origin, .field = field, .value = value.dump(), .expected = expected});
  std::vector<std::uint64_t> out;
  for (const json& item : value) {
    if (!item.is_number_unsigned()) {
      throw Error("list item is not a non-negative integer", {.file = origin, .field = field, .value = item.dump(), .expected = expected});
    }
    out.push_back(item.get<std::uint64_t>());
  }
  return out;
}

std::string list_text(const std::vector<std::uint64_t>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + std::to_string(values[i]);
  return out + "]";
}

SafetensorsEntry parse_entry(const std::string& name, const json& value, const std::string& origin) {
  if (!value.is_object()) {
    throw Error("tensor entry is not an object", {.file = origin, .field = name, .value = value.dump().substr(0, 40),
                                                  .expected = "{\"dtype\", \"shape\", \"data_offsets\"}"});
  }
  const auto member = [&](const char* key) -> const json& {
    const auto it = value.find(key);
    if (it == value.end()) throw Error("tensor entry lacks a key", {.file = origin, .field = name + "." + key});
    return *it;
  };
  SafetensorsEntry e;
  e.name = name;
  e.dtype = parse_dtype(member("dtype"), origin, name + ".dtype");
  const std::string shape_field = name + ".shape";
  for (const std::uint64_t d : parse_unsigned_list(member("shape"), origin, shape_field, "a list of non-negative integers")) {
    if (d > static_cast<std::uint64_t>(INT64_MAX)) throw Error("dimension too large", {.file = origin, .field = shape_field, .value = std::to_string(d)});
    e.shape.push_back(static_cast<std::int64_t>(d));
  }
  const std::string offsets_field = name + ".data_offsets";
  const auto offsets = parse_unsigned_list(member("data_offsets"), origin, offsets_field, "[begin, end]");
  if (offsets.size() != 2 || offsets[0] > offsets[1]) {
    throw Error("data_offsets must be [begin, end] with begin <= end", {.file = origin, .field = offsets_field, .value = list_text(offsets)});
  }
  e.begin = offsets[0];
  e.end = offsets[1];
  const auto size = checked_byte_size(e.dtype, e.shape);
  if (!size) throw Error("shape is too large", {.file = origin, .field = shape_field, .expected = "a product of dimensions that fits int64"});
  if (*size != e.end - e.begin) {
    throw Error("data_offsets do not match dtype and shape", {.file = origin, .field = offsets_field,
                                                              .value = list_text(offsets) + " = " + std::to_string(e.end - e.begin) + " bytes",
                                                              .expected = std::to_string(*size) + " bytes for " +
                                                                          safetensors_name(e.dtype) + " " +
                                                                          list_text(std::vector<std::uint64_t>(e.shape.begin(), e.shape.end()))});
  }
  return e;
}

json parse_json(std::string_view text, const std::string& origin) {
  // The parser callback sees every key; nlohmann keeps only the last of duplicate keys, so duplicates
  // are caught here. The depth check keeps hostile nesting from costing time and memory.
  std::set<std::string> names;
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) && depth >= max_json_depth) {
      throw Error("header JSON is nested too deeply", {.file = origin, .field = "header",
                                                      .expected = "tensor entries with flat lists of integers"});
    }
    if (event == json::parse_event_t::key && depth == 1 && !names.insert(parsed.get<std::string>()).second) {
      throw Error("tensor name appears twice", {.file = origin, .field = parsed.get<std::string>(), .expected = "unique names"});
    }
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), check);
  } catch (const json::exception& e) {
    throw Error("header is not valid JSON", {.file = origin, .field = "header", .value = e.what()});
  }
}

}  // namespace

SafetensorsHeader parse_safetensors_header(std::span<const std::uint8_t> file_bytes, const std::string& origin) {
  if (file_bytes.size() < 8) {
    throw Error("file is too short for a safetensors header", {.file = origin, .field = "header length",
                                                              .value = std::to_string(file_bytes.size()) + " bytes",
                                                              .expected = "at least 8 bytes"});
  }
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(file_bytes[static_cast<std::size_t>(i)]) << (8 * i);
  if (n > max_header_length) {
    throw Error("header length is implausibly large", {.file = origin, .field = "header length", .value = std::to_string(n),
                                                       .expected = "at most " + std::to_string(max_header_length)});
  }
  if (n > file_bytes.size() - 8) {
    throw Error("header length runs past the end of the file", {.file = origin, .field = "header length",
                                                                .value = std::to_string(n),
                                                                .expected = "at most " + std::to_string(file_bytes.size() - 8)});
  }
  if (n == 0 || file_bytes[8] != '{') {
    throw Error("header is not a JSON object", {.file = origin, .field = "header", .expected = "JSON starting with '{'"});
  }
  const std::string_view text(reinterpret_cast<const char*>(file_bytes.data()) + 8, static_cast<std::size_t>(n));
  const json root = parse_json(text, origin);
  if (!root.is_object()) throw Error("header is not a JSON object", {.file = origin, .field = "header"});

  SafetensorsHeader header;
  header.data_offset = 8 + n;
  for (const auto& [key, value] : root.items()) {
    if (key != metadata_key) {
      header.entries.push_back(parse_entry(key, value, origin));
      continue;
    }
    if (value.is_null()) continue;
    if (!value.is_object()) throw Error("__metadata__ is not an object", {.file = origin, .field = std::string(metadata_key), .expected = "a string-to-string map"});
    for (const auto& [meta_key, meta_value] : value.items()) {
      if (!meta_value.is_string()) {
        throw Error("metadata value is not a string", {.file = origin, .field = std::string(metadata_key) + "." + meta_key,
                                                       .value = meta_value.dump().substr(0, 40), .expected = "a string"});
      }
      header.metadata[meta_key] = meta_value.get<std::string>();
    }
  }

  std::sort(header.entries.begin(), header.entries.end(), [](const SafetensorsEntry& a, const SafetensorsEntry& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  const std::uint64_t buffer_size = file_bytes.size() - header.data_offset;
  std::uint64_t covered = 0;
  const SafetensorsEntry* previous = nullptr;
  for (const SafetensorsEntry& e : header.entries) {
    if (e.begin != covered) {
      throw Error(e.begin < covered ? "tensor overlaps '" + previous->name + "'" : "hole in the data buffer before this tensor",
                  {.file = origin, .field = e.name + ".data_offsets", .value = "begins at " + std::to_string(e.begin),
                   .expected = "begin " + std::to_string(covered)});
    }
    if (e.end > buffer_size) {
      throw Error("tensor runs past the end of the file", {.file = origin, .field = e.name + ".data_offsets",
                                                           .value = "ends at " + std::to_string(e.end),
                                                           .expected = "at most " + std::to_string(buffer_size)});
    }
    covered = e.end;
    previous = &e;
  }
  if (covered != buffer_size) {
    throw Error("tensors do not cover the data buffer", {.file = origin, .field = "data_offsets",
                                                         .value = std::to_string(covered) + " bytes covered",
                                                         .expected = std::to_string(buffer_size) + " bytes after the header"});
  }
  return header;
}

SafetensorsFile::SafetensorsFile(const std::filesystem::path& path)
    : path_(path), mapping_(std::make_unique<MappedFile>(path)), header_(parse_safetensors_header(mapping_->bytes(), path.string())) {
  for (std::size_t i = 0; i < header_.entries.size(); ++i) index_.emplace(header_.entries[i].name, i);
}

SafetensorsFile::~SafetensorsFile() = default;

const SafetensorsEntry* SafetensorsFile::find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &header_.entries[it->second];
}

std::span<const std::uint8_t> SafetensorsFile::bytes(const SafetensorsEntry& entry) const {
  return mapping_->bytes().subspan(header_.data_offset + entry.begin, entry.end - entry.begin);
}

void write_safetensors(const std::filesystem::path& path, const std::map<std::string, NdArray>& tensors,
                       const std::map<std::string, std::string>& metadata) {
  std::vector<const std::pair<const std::string, NdArray>*> order;
  for (const auto& item : tensors) {
    const auto& [name, array] = item;
    if (name == metadata_key) throw Error("tensor name is reserved", {.file = path.string(), .field = name});
    const auto size = checked_byte_size(array.dtype, array.shape);
    if (!size || *size != array.bytes.size()) {
      throw Error("array bytes do not match its shape", {.file = path.string(), .field = name,
                                                         .value = std::to_string(array.bytes.size()) + " bytes"});
    }
    order.push_back(&item);
  }
  // Larger dtypes first keeps every tensor aligned to its element size once the data start is 8-aligned.
  std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) {
    return dtype_size(a->second.dtype) > dtype_size(b->second.dtype);
  });

  json header = json::object();
  if (!metadata.empty()) header[std::string(metadata_key)] = metadata;
  std::uint64_t offset = 0;
  for (const auto* item : order) {
    const NdArray& array = item->second;
    header[item->first] = {{"dtype", safetensors_name(array.dtype)},
                           {"shape", array.shape},
                           {"data_offsets", {offset, offset + array.bytes.size()}}};
    offset += array.bytes.size();
  }
  std::string text;
  try {
    text = header.dump();
  } catch (const json::exception& e) {
    throw Error("tensor names and metadata must be valid UTF-8", {.file = path.string(), .field = "header", .value = e.what()});
  }
  text.append((8 - text.size() % 8) % 8, ' ');

  write_atomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    std::uint8_t length[8];
    for (int i = 0; i < 8; ++i) length[i] = static_cast<std::uint8_t>(std::uint64_t(text.size()) >> (8 * i));
    out.write(reinterpret_cast<const char*>(length), 8);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    for (const auto* item : order) {
      out.write(reinterpret_cast<const char*>(item->second.bytes.data()), static_cast<std::streamsize>(item->second.bytes.size()));
    }
    out.close();
    if (!out) throw Error("could not write file", {.file = path.string()});
  });
}

}  // namespace genzi
