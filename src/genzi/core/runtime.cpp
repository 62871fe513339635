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
  // What is missing is worked out before anything is set: this process runs under what it started with, so its
  // environment must go on saying that unless the program is re-executed with the new values.
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const bool add_huge_pages = tunables == nullptr || std::strstr(tunables, "glibc.malloc.hugetlb") == nullptr;
  // A wait policy of the user's own sets its own spinning; leave both alone then.
  const bool add_spin_count = std::getenv("GOMP_SPINCOUNT") == nullptr && std::getenv("OMP_WAIT_POLICY") == nullptr;
  // The marker stops a loop if the exec'd program still does not see the settings.
  if ((!add_huge_pages && !add_spin_count) || std::getenv("GENZI_REEXECED") != nullptr) return;
  const std::string old_tunables = tunables != nullptr ? tunables : "";
  if (add_huge_pages) {
    const std::string value =
        old_tunables.empty() ? std::string(kHugePagesTunable) : old_tunables + ":" + kHugePagesTunable;
    setenv("GLIBC_TUNABLES", value.c_str(), 1);
  }
  if (add_spin_count) setenv("GOMP_SPINCOUNT", kOpenMpSpinCount, 1);
  setenv("GENZI_REEXECED", "1", 1);
  execv("/proc/self/exe", argv);
  // exec failed: carry on as started, and say so to child processes.
  if (add_huge_pages) {
    if (tunables != nullptr) setenv("GLIBC_TUNABLES", old_tunables.c_str(), 1);
    else unsetenv("GLIBC_TUNABLES");
  }
  if (add_spin_count) unsetenv("GOMP_SPINCOUNT");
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
