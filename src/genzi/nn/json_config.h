#pragma once
// A model folder's JSON config (config.json, scheduler_config.json, model_index.json, tokenizer_config.json):
// typed field access whose errors name the file, the field and what was expected.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::nn {

class JsonConfig {
 public:
  JsonConfig(std::filesystem::path file, nlohmann::json json);

  const std::filesystem::path& file() const { return file_; }
  const nlohmann::json& json() const { return json_; }
  // A field present with the JSON value null counts as absent (diffusers writes null for "use the default").
  bool has(const std::string& field) const;

  template <typename T>
  T require(const std::string& field) const {
    if (!has(field)) throw Error("missing config field", {.file = file_.string(), .field = field, .expected = type_name<T>()});
    return convert<T>(field);
  }
  template <typename T>
  T get(const std::string& field, T fallback) const {
    return has(field) ? convert<T>(field) : fallback;
  }
  // A list field where diffusers also accepts one number for every entry (e.g. attention_head_dim).
  std::vector<int> get_int_list(const std::string& field, std::size_t count, std::vector<int> fallback) const;

 private:
  template <typename T>
  static std::string type_name();
  template <typename T>
  T convert(const std::string& field) const {
    if constexpr (std::is_same_v<T, double>) {
      // Python's json writes the non-finite floats (e.g. lambda_min_clipped) as bare words; the reader keeps
      // them as these strings.
      const nlohmann::json& value = json_.at(field);
      if (value.is_string()) {
        const std::string& word = value.get_ref<const std::string&>();
        if (word == "Infinity") return std::numeric_limits<double>::infinity();
        if (word == "-Infinity") return -std::numeric_limits<double>::infinity();
        if (word == "NaN") return std::numeric_limits<double>::quiet_NaN();
      }
    }
    try {
      return json_.at(field).get<T>();
    } catch (const nlohmann::json::exception&) {
      throw Error("config field has the wrong type",
                  {.file = file_.string(), .field = field, .value = json_.at(field).dump(), .expected = type_name<T>()});
    }
  }

  std::filesystem::path file_;
  nlohmann::json json_;
};

// Reads and parses `file` (must hold a JSON object). Python's bare NaN, Infinity and -Infinity are accepted.
JsonConfig read_json_config(const std::filesystem::path& file);

template <>
inline std::string JsonConfig::type_name<int>() { return "an integer"; }
template <>
inline std::string JsonConfig::type_name<std::int64_t>() { return "an integer"; }
template <>
inline std::string JsonConfig::type_name<double>() { return "a number"; }
template <>
inline std::string JsonConfig::type_name<bool>() { return "true or false"; }
template <>
inline std::string JsonConfig::type_name<std::string>() { return "a string"; }
template <>
inline std::string JsonConfig::type_name<std::vector<int>>() { return "a list of integers"; }
template <>
inline std::string JsonConfig::type_name<std::vector<double>>() { return "a list of numbers"; }
template <>
inline std::string JsonConfig::type_name<std::vector<std::string>>() { return "a list of strings"; }

}  // namespace genzi::nn
