#include "cli_common.h"

#include <CLI/CLI.hpp>
#include <cmath>

#include "genzi/core/error.h"

namespace genzi::cli {

Eigen::Vector3d parse_vec3(const std::string& text, const std::string& flag) {
  const Error malformed("malformed point", {.field = flag, .value = "'" + text + "'", .expected = "three finite numbers x,y,z"});
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ',') parts.emplace_back();
    else parts.back() += c;
  }
  if (parts.size() != 3) throw malformed;
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    std::size_t used = 0;
    try {
      out[i] = std::stod(parts[i], &used);
    } catch (const std::exception&) {
      throw malformed;
    }
    while (used < parts[i].size() && std::isspace(static_cast<unsigned char>(parts[i][used]))) ++used;
    if (used != parts[i].size() || !std::isfinite(out[i])) throw malformed;
  }
  return out;
}

void add_config_flags(CLI::App& command, ConfigFlags& flags) {
  command.add_option("--config", flags.config_file, "YAML file merged over the defaults")->check(CLI::ExistingFile);
  command.add_option("--set", flags.overrides, "override a config value: --set views.max_views=8 (repeatable)");
}

Config resolve_config(const ConfigFlags& flags) {
  Config config = Config::defaults();
  if (!flags.config_file.empty()) config.merge_file(flags.config_file);
  for (const std::string& assignment : flags.overrides) config.apply_override(assignment);
  return config;
}

}  // namespace genzi::cli
