#!/usr/bin/env bash
# The test command: builds what changed, prepares the oracle environment, and runs every test with ctest.
#   scripts/test.sh               Release build in build/
#   scripts/test.sh --sanitize    ASan + UBSan build in build-asan/ (tests only)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export GLIBC_TUNABLES="${GLIBC_TUNABLES:+$GLIBC_TUNABLES:}glibc.malloc.hugetlb=1"

if [ "${1:-}" = "--sanitize" ]; then
  export GENZI_BUILD_DIR="$repo/build-asan"
  # libtorch's own allocations trip LeakSanitizer without being ours to fix; ODR checks misfire on Debian's libs.
  export ASAN_OPTIONS="detect_leaks=0:detect_odr_violation=0:abort_on_error=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # The two house generations, the clean-room fit and the same-seed rerun run thousands of optimiser steps
  # through code the other tests already cover under the sanitizers; instrumented, they alone took 18 of CI's
  # 90 minutes.
  long_cases="Generate.SitsInTheArmchairOfTheHouse:Generate.LiesOnTheDoubleBedOfTheHouse:Generate.SameSeedSameResult"
  long_cases+=":SyntheticBenchmark.CleanRoomCaseFitsWithinFifteenMillimetres"
  # -O1 -g1 (line tables for the reports' stack traces): instrumented torch code compiles ~13 % faster than at -O2.
  "$repo/scripts/build.sh" -DGENZI_SANITIZE=ON -DGENZI_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
    "-DGENZI_TEST_EXCLUDE=$long_cases"
else
  "$repo/scripts/build.sh"
fi
"$repo/scripts/setup-oracles.sh"
# ctest runs two suites at once on our two cores (each suite is one process, cmake/GenziTestSuites.cmake): one
# thread each (torch and TBB, and the Python oracles' torch) instead of two each.
export GENZI_THREADS="${GENZI_THREADS:-1}" OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
ctest --test-dir "${GENZI_BUILD_DIR:-$repo/build}" --output-on-failure -j 2 --timeout 600
