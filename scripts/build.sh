#!/usr/bin/env bash
# Configures and builds genzi (Release) into build/. Extra arguments go to the CMake configure step.
# GENZI_TARGETS (space-separated) builds only those targets and what they need; unset, everything.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GENZI_BUILD_DIR:-$repo/build}"
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
# Two jobs: a torch translation unit peaks near 1 GB, and our machines have two cores.
targets=()
for target in ${GENZI_TARGETS:-}; do targets+=(--target "$target"); done
cmake --build "$build" -j "${GENZI_JOBS:-2}" "${targets[@]}"
