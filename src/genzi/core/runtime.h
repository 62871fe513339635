#pragma once
// Process-wide runtime settings that the deps notes measured as essential on our machines.

namespace genzi::runtime {

// glibc only madvises transparent huge pages for its mmapped chunks when GLIBC_TUNABLES asks for it
// (first-touch page faults are ~13 us per 4 KiB page in this VM: 10x slower torch temporaries without it).
// The tunable is read at process start, so if it is missing this re-executes the program with it set.
// Returns normally when the tunable is already active or the re-exec is impossible.
void ensure_hugetlb(int argc, char** argv);

// libtorch defaults to one intra-op thread here; use every core, or `threads` when > 0, or else the
// GENZI_THREADS environment variable when set (the test script sets 1: ctest runs two tests at once, and two
// processes of two threads each on two cores made the longest tests 2-8x slower). TBB gets the same count.
void configure_threads(int threads = 0);

// Both of the above; every entry point (CLI, test main, benchmarks) calls this first.
void init(int argc, char** argv);

}  // namespace genzi::runtime
