#pragma once
// Process-wide runtime settings that the deps notes measured as essential on our machines.

namespace genzi::runtime {

// Settings that glibc and libgomp read once, at process start, so if one is missing this re-executes the program
// with it set (each is left as it is when the environment already sets it):
// - GLIBC_TUNABLES=glibc.malloc.hugetlb=1: glibc only madvises transparent huge pages for its mmapped chunks when
//   asked (first-touch page faults are ~13 us per 4 KiB page in this VM: 10x slower torch temporaries without it).
// - GOMP_SPINCOUNT=kOpenMpSpinCount, unless OMP_WAIT_POLICY is set: an idle OpenMP worker spins this many rounds
//   before it sleeps (libgomp's default is 300,000). A fit alternates short ATen ops with TBB loops, and on two
//   cores the worker spinning after every op took a core from TBB's threads (bench/README.md, "Shared vertices
//   settled inside the pair loop": the speed case's self-collision detection 6.9 -> 5.8 s).
// Returns normally when nothing is missing or the re-exec is impossible.
inline constexpr const char* kHugePagesTunable = "glibc.malloc.hugetlb=1";
inline constexpr const char* kOpenMpSpinCount = "30000";
void ensure_startup_environment(int argc, char** argv);

// libtorch defaults to one intra-op thread here; use every core, or `threads` when > 0, or else the
// GENZI_THREADS environment variable when set (the test script sets 1: ctest runs two tests at once, and two
// processes of two threads each on two cores made the longest tests 2-8x slower). TBB gets the same count.
void configure_threads(int threads = 0);

// Both of the above; every entry point (CLI, test main, benchmarks) calls this first.
void init(int argc, char** argv);

}  // namespace genzi::runtime
