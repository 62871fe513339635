#pragma once
// Config files compiled into the binary, so it runs from anywhere: configs/default.yaml (read by
// Config::defaults) and configs/demo.yaml, the demo's lighter settings.
#include <string_view>

namespace genzi {
extern const std::string_view default_config_yaml;
extern const std::string_view demo_config_yaml;
}  // namespace genzi
