// parse_npz on arbitrary bytes: an archive or a genzi::Error, never a crash, a leak or an allocation
// the input cannot justify.
#include "fuzz_common.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  genzi::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    std::vector<std::string> skipped;
    const genzi::NpzArchive archive = genzi::parse_npz(genzi::fuzz::input(data, size), "fuzz.npz", &skipped);
    for (const auto& [name, array] : archive) {
      if (array.bytes.size() != static_cast<std::size_t>(array.numel()) * genzi::dtype_size(array.dtype)) __builtin_trap();
    }
  } catch (const genzi::Error&) {
  }
  return 0;
}
