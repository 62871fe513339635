#pragma once
// What the benchmarks report besides time: the process's peak memory and its CPU time over all threads
// (on a shared machine, cpu seconds / cores estimates the wall time on dedicated cores).
#include <sys/resource.h>

namespace genzi::bench {

// Peak resident set of the whole process (libtorch included), MiB; ru_maxrss is in KiB on Linux.
inline double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

inline double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace genzi::bench
