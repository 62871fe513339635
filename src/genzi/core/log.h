#pragma once
// Logging front end. spdlog stays in log.cpp: its header costs ~8 s per TU.
#include <string>
#include <string_view>

namespace genzi::log {

enum class Level { debug, info, warn, error };

void set_level(Level level);
Level parse_level(std::string_view name);  // "debug" | "info" | "warn" | "error"; throws genzi::Error otherwise

void debug(std::string_view message);
void info(std::string_view message);
void warn(std::string_view message);
void error(std::string_view message);

}  // namespace genzi::log
