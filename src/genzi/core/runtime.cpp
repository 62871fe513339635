#include "genzi/core/runtime.h"

#include <ATen/Parallel.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

namespace genzi::runtime {

void ensure_hugetlb(int /*argc*/, char** argv) {
  constexpr const char* tunable = "glibc.malloc.hugetlb=1";
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (current != nullptr && std::strstr(current, "glibc.malloc.hugetlb") != nullptr) return;
  // A marker stops a loop if the exec'd program still does not see the tunable.
  if (std::getenv("GENZI_REEXECED") != nullptr) return;
  std::string value = current != nullptr && *current != '\0' ? std::string(current) + ":" + tunable : tunable;
  setenv("GLIBC_TUNABLES", value.c_str(), 1);
  setenv("GENZI_REEXECED", "1", 1);
  execv("/proc/self/exe", argv);
  // exec failed: carry on without huge pages.
}

void configure_threads(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(threads);
}

void init(int argc, char** argv) {
  ensure_hugetlb(argc, argv);
  configure_threads();
}

}  // namespace genzi::runtime
