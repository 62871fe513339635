#pragma once
// Flags and argument parsing shared by the subcommands, so every command reads them the same way.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "genzi/core/config.h"

namespace CLI {
class App;
}

namespace genzi::cli {

// "x,y,z" -> vector. Throws genzi::Error naming `flag` on anything else (missing parts, junk, NaN).
Eigen::Vector3d parse_vec3(const std::string& text, const std::string& flag);

// --config FILE and repeated --set key=value.
struct ConfigFlags {
  std::string config_file;
  std::vector<std::string> overrides;
};
void add_config_flags(CLI::App& command, ConfigFlags& flags);
// Defaults, then the file, then the overrides in order.
Config resolve_config(const ConfigFlags& flags);

}  // namespace genzi::cli
