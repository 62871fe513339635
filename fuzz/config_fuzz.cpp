// Config::merge_yaml on arbitrary text over the compiled-in defaults: it must either merge or throw
// genzi::Error (a yaml-cpp exception escaping is a finding too).
#include <string_view>

#include "fuzz_common.h"
#include "genzi/core/config.h"
#include "genzi/core/error.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  genzi::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const genzi::Config defaults = genzi::Config::defaults();
  genzi::Config config = defaults;
  try {
    config.merge_yaml(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
    (void)config.to_yaml();
  } catch (const genzi::Error&) {
  }
  return 0;
}
