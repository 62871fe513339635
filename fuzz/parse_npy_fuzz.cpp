// parse_npy on arbitrary bytes: it must either return an array or throw genzi::Error. An array that
// parses must also survive serialize_npy -> parse_npy unchanged (a check of the writer and the
// Fortran transposition against each other).
#include "fuzz_common.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  genzi::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  genzi::NdArray array;
  try {
    array = genzi::parse_npy(genzi::fuzz::input(data, size), "fuzz.npy");
  } catch (const genzi::Error&) {
    return 0;
  }
  const genzi::NdArray again = genzi::parse_npy(genzi::serialize_npy(array), "reserialized.npy");
  if (again.dtype != array.dtype || again.shape != array.shape || again.bytes != array.bytes) __builtin_trap();
  if (array.numel() > 0) (void)array.as_double(array.numel() - 1);
  return 0;
}
