// parse_safetensors_header on arbitrary bytes. A header that parses must describe byte ranges inside
// the input, so a caller may slice them without further checks.
#include "fuzz_common.h"
#include "genzi/core/error.h"
#include "genzi/core/safetensors.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  genzi::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const genzi::SafetensorsHeader header = genzi::parse_safetensors_header(genzi::fuzz::input(data, size), "fuzz.safetensors");
    for (const genzi::SafetensorsEntry& e : header.entries) {
      if (e.begin > e.end || header.data_offset + e.end > size) __builtin_trap();
      const auto bytes = genzi::checked_byte_size(e.dtype, e.shape);
      if (!bytes || *bytes != e.end - e.begin) __builtin_trap();
    }
  } catch (const genzi::Error&) {
  }
  return 0;
}
