#include "genzi/core/runtime.h"

#include <ATen/Parallel.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

namespace genzi::runtime {

void ensure_startup_environment(int /*argc*/, char** argv) {
  bool missing = false;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables == nullptr || std::strstr(tunables, "glibc.malloc.hugetlb") == nullptr) {
    const std::string value = tunables != nullptr && *tunables != '\0'
                                  ? std::string(tunables) + ":" + kHugePagesTunable
                                  : std::string(kHugePagesTunable);
    setenv("GLIBC_TUNABLES", value.c_str(), 1);
    missing = true;
  }
  // A wait policy of the user's own sets its own spinning; leave both alone then.
  if (std::getenv("GOMP_SPINCOUNT") == nullptr && std::getenv("OMP_WAIT_POLICY") == nullptr) {
    setenv("GOMP_SPINCOUNT", kOpenMpSpinCount, 1);
    missing = true;
  }
  // A marker stops a loop if the exec'd program still does not see the settings.
  if (!missing || std::getenv("GENZI_REEXECED") != nullptr) return;
  setenv("GENZI_REEXECED", "1", 1);
  execv("/proc/self/exe", argv);
  // exec failed: carry on without them.
}

namespace {

// GENZI_THREADS as a positive count, or 0 when unset; a malformed value is reported and ignored.
int threads_from_environment() {
  const char* text = std::getenv("GENZI_THREADS");
  if (text == nullptr || *text == '\0') return 0;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value <= 0 || value > 4096) {
    std::fprintf(stderr, "genzi: ignoring GENZI_THREADS=\"%s\" (expected a positive whole number)\n", text);
    return 0;
  }
  return static_cast<int>(value);
}

}  // namespace

void configure_threads(int threads) {
  if (threads <= 0) threads = threads_from_environment();
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(threads);
  // TBB (SDF build, rendering, ray batches) follows the same count; the control holds for the process's life.
  static std::unique_ptr<tbb::global_control> tbb_threads;
  tbb_threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<std::size_t>(threads));
}

void init(int argc, char** argv) {
  ensure_startup_environment(argc, argv);
  configure_threads();
}

}  // namespace genzi::runtime
