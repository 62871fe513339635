#pragma once
// Run configuration: YAML with compiled-in defaults (configs/default.yaml) that mirror the reference,
// plus config files and dotted command-line overrides (`--set views.max_views=8`). Only keys that the
// defaults declare are accepted, and a value must have the default's kind (number, bool, text, list).
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace genzi {

class Config {
 public:
  static Config defaults();
  Config(const Config&);
  Config& operator=(const Config&);
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  ~Config();

  // Merges a YAML file over the current values.
  void merge_file(const std::filesystem::path& path);
  // Merges YAML text; `origin` names it in errors.
  void merge_yaml(std::string_view yaml_text, const std::string& origin);
  // "key.sub=value", where value is parsed as YAML (so lists read "[1, 2, 3]").
  void apply_override(std::string_view assignment);
  void set(std::string_view dotted_key, std::string_view yaml_value, const std::string& origin = "--set");

  double number(std::string_view key) const;
  int integer(std::string_view key) const;
  bool flag(std::string_view key) const;
  std::string text(std::string_view key) const;
  std::vector<double> numbers(std::string_view key) const;
  // A list of numbers, or nullopt when the value is null.
  std::optional<std::vector<double>> optional_numbers(std::string_view key) const;
  bool has(std::string_view key) const;

  std::string to_yaml() const;
  // Writes the resolved config atomically (every run writes it next to its outputs).
  void write(const std::filesystem::path& path) const;

 private:
  struct Impl;
  explicit Config(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace genzi
