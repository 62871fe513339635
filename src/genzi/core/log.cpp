#include "genzi/core/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "genzi/core/error.h"

namespace genzi::log {
namespace {

spdlog::logger& logger() {
  // Logs go to stderr so that stdout stays clean for machine-readable output.
  static auto instance = [] {
    auto l = spdlog::stderr_color_mt("genzi");
    l->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *instance;
}

}  // namespace

void set_level(Level level) {
  static constexpr spdlog::level::level_enum map[] = {spdlog::level::debug, spdlog::level::info,
                                                      spdlog::level::warn, spdlog::level::err};
  logger().set_level(map[static_cast<int>(level)]);
}

Level parse_level(std::string_view name) {
  if (name == "debug") return Level::debug;
  if (name == "info") return Level::info;
  if (name == "warn") return Level::warn;
  if (name == "error") return Level::error;
  throw Error("unknown log level", {.field = "--log-level", .value = std::string(name),
                                    .expected = "debug, info, warn or error"});
}

void debug(std::string_view message) { logger().debug("{}", message); }
void info(std::string_view message) { logger().info("{}", message); }
void warn(std::string_view message) { logger().warn("{}", message); }
void error(std::string_view message) { logger().error("{}", message); }

}  // namespace genzi::log
