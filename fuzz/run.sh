#!/usr/bin/env bash
# Builds the libFuzzer targets in build-fuzz/ and fuzzes each for a bounded time, after replaying the
# saved crash inputs under fuzz/regressions/<target>/. Fails if any target crashes.
# Usage: fuzz/run.sh [seconds per target, default 30]
set -euo pipefail
seconds=${1:-30}
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build-fuzz
jobs=${GENZI_FUZZ_JOBS:-2}

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DGENZI_FUZZ=ON -DGENZI_BUILD_TESTS=OFF -DGENZI_BUILD_BENCH=OFF >/dev/null
targets=(safetensors_header parse_npy parse_npz npz_members config)
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"

# Largest input per target: several times the biggest seed, small enough for fast iterations.
declare -A max_len=([safetensors_header]=4096 [parse_npy]=4096 [parse_npz]=16384 [npz_members]=8192 [config]=8192)
failed=()
for target in "${targets[@]}"; do
  binary=$build/bin/fuzz_$target
  work=$build/fuzz-work/$target
  mkdir -p "$work/corpus" "$work/artifacts"
  regressions=("$root/fuzz/regressions/$target"/*)
  if [ -e "${regressions[0]}" ]; then
    echo "== $target: replaying ${#regressions[@]} regression inputs"
    "$binary" -rss_limit_mb=2048 -timeout=10 "${regressions[@]}" >"$work/replay.log" 2>&1 ||
      { tail -40 "$work/replay.log"; failed+=("$target (regression)"); continue; }
  fi
  echo "== $target: fuzzing for ${seconds}s"
  # New inputs go to the first (scratch) corpus folder; the committed seeds are only read.
  if ! "$binary" -max_total_time="$seconds" -max_len="${max_len[$target]}" -rss_limit_mb=2048 -timeout=10 \
      -dict="$root/fuzz/dict/$target.dict" -artifact_prefix="$work/artifacts/" -print_final_stats=1 \
      "$work/corpus" "$root/fuzz/corpus/$target" \
      >"$work/fuzz.log" 2>&1; then
    tail -60 "$work/fuzz.log"
    failed+=("$target")
    continue
  fi
  grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$work/fuzz.log" | tr '\n' ' '
  echo
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzzing found problems in: ${failed[*]} (crash inputs are in $build/fuzz-work/<target>/artifacts/)" >&2
  exit 1
fi
echo "all fuzz targets ran ${seconds}s without a crash"
