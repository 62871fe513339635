#include "genzi/nn/json_config.h"

#include <fmt/format.h>

#include <cstring>

#include "genzi/core/atomic_file.h"

namespace genzi::nn {

JsonConfig::JsonConfig(std::filesystem::path file, nlohmann::json json) : file_(std::move(file)), json_(std::move(json)) {
  genzi::require(json_.is_object(), "config is not a JSON object", {.file = file_.string(), .expected = "{...}"});
}

bool JsonConfig::has(const std::string& field) const {
  const auto it = json_.find(field);
  return it != json_.end() && !it->is_null();
}

std::vector<int> JsonConfig::get_int_list(const std::string& field, std::size_t count, std::vector<int> fallback) const {
  std::vector<int> values = std::move(fallback);
  if (has(field)) {
    const nlohmann::json& value = json_.at(field);
    if (value.is_number_integer()) {
      values.assign(count, value.get<int>());
    } else {
      values = convert<std::vector<int>>(field);
    }
  }
  genzi::require(values.size() == count, "config list has the wrong length",
          {.file = file_.string(), .field = field, .value = std::to_string(values.size()),
           .expected = fmt::format("{} entries (or one integer)", count)});
  return values;
}

namespace {

// Python's json.dumps writes non-finite floats as the bare words NaN, Infinity and -Infinity, which JSON
// lacks: outside strings they become the strings JsonConfig::get<double> reads back.
std::string quote_non_finite_words(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[++i];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    bool replaced = false;
    for (const char* word : {"-Infinity", "Infinity", "NaN"}) {
      if (text.compare(i, std::strlen(word), word) == 0) {
        out += '"';
        out += word;
        out += '"';
        i += std::strlen(word) - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

}  // namespace

JsonConfig read_json_config(const std::filesystem::path& file) {
  genzi::require(std::filesystem::is_regular_file(file), "config file not found", {.file = file.string(), .expected = "a JSON file"});
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(quote_non_finite_words(read_file(file)));
  } catch (const nlohmann::json::parse_error& error) {
    throw Error(fmt::format("config is not valid JSON ({})", error.what()), {.file = file.string()});
  }
  return JsonConfig(file, std::move(json));
}

}  // namespace genzi::nn
