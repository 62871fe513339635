#!/usr/bin/env bash
# ViTPose forward at 256×192, genzi against transformers 4.48 on the same libtorch, in one run.
#
#   bench/pose2d/run.sh [--threads N] [--repeats R] [--warmup W] [--dtype fp32|bf16] [--batches 1,4]
#                       [--models vitpose-base-simple,vitpose-plus-base] [--bin PATH] [--root DIR] [--out FILE.jsonl]
#   bench/pose2d/run.sh --validate [--models ...] [--batches 1]   # heatmaps of both sides, max |difference|
#   bench/pose2d/run.sh --table FILE.jsonl                        # print the table of an earlier run again
#
# Makes the random-weight model folders if missing (make_vitpose_models.py; ROOT = --root, else
# $GENZI_BENCH_MODELS, else ~/.cache/genzi/bench-models; about 850 MB), then for each model and batch runs
# transformers_vitpose_bench.py, then genzi_vitpose_bench, each in a fresh process with the same threads, seeded
# input and dtype, and prints both median times, genzi/transformers and both peak RSS. Every JSON line goes to
# --out (default ROOT/results/pose2d-<UTC time>.jsonl). Defaults: 2 threads, 1 warm-up and 3 timed calls, fp32.
# Timings mean something only on an idle machine: the load average is printed with the table.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
here="$repo/bench/pose2d"
python="$repo/.venv-oracles-pose/bin/python"
threads=2 repeats=3 warmup=1 dtype=fp32 batches=1,4 models=vitpose-base-simple,vitpose-plus-base
bin="$repo/build/bin/genzi_vitpose_bench"
root="${GENZI_BENCH_MODELS:-$HOME/.cache/genzi/bench-models}"
out="" table="" validate=0

while [[ $# -gt 0 ]]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --dtype) dtype="$2"; shift 2 ;;
    --batches) batches="$2"; shift 2 ;;
    --models) models="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --root) root="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --table) table="$2"; shift 2 ;;
    --validate) validate=1; shift ;;
    -h|--help) sed -n '2,14p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

print_table() {
  "$python" - "$1" <<'EOF'
import json, sys
rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
pairs = {}
for r in rows:
    pairs.setdefault((r['model'], r['batch'], r['dtype'], r['threads']), {})[r['side']] = r
def seconds(r):
    return 'failed' if r is None or r.get('median_s') is None else f"{r['median_s'] * 1000:.1f}"
def cpu(r):
    return '—' if r is None or r.get('cpu_s_per_call') is None else f"{r['cpu_s_per_call'] * 1000:.0f}"
def first(r):
    return '—' if r is None or not r.get('warmup_s') else f"{r['warmup_s'][0]:.2f}"
def rss(r):
    return '—' if r is None else f"{r['rss_load_mib']:,.0f} / {r['peak_rss_mib']:,.0f}"
print('| model | batch | dtype | threads | transformers ms | genzi ms | genzi/transformers | CPU ms per call t / g '
      '| first call s t / g | transformers peak RSS MiB (load / calls) | genzi peak RSS MiB (load / calls) |')
print('|---|---|---|---|---|---|---|---|---|---|---|')
for (model, batch, dtype, threads), sides in pairs.items():
    t, g = sides.get('transformers'), sides.get('genzi')
    ratio = f"{g['median_s'] / t['median_s']:.2f}" if t and g and t.get('median_s') and g.get('median_s') else '—'
    print(f'| {model} | {batch} | {dtype} | {threads} | {seconds(t)} | {seconds(g)} | {ratio} | {cpu(t)} / {cpu(g)} '
          f'| {first(t)} / {first(g)} | {rss(t)} | {rss(g)} |')
EOF
}

if [[ -n "$table" ]]; then print_table "$table"; exit 0; fi

[[ -x "$bin" ]] || { echo "run.sh: $bin not built (ninja -C build genzi_vitpose_bench) or give --bin" >&2; exit 2; }
"$python" "$here/make_vitpose_models.py" "$root"
# Both sides re-exec themselves with this if it is missing; set here so neither needs to.
export GLIBC_TUNABLES="${GLIBC_TUNABLES:+$GLIBC_TUNABLES:}glibc.malloc.hugetlb=1"

if [[ "$validate" == 1 ]]; then
  scratch="$(mktemp -d)"
  trap 'rm -rf "$scratch"' EXIT
  status=0
  for model in ${models//,/ }; do
    for batch in ${batches//,/ }; do
      common=(--model "$root/$model" --batch "$batch" --threads "$threads" --dtype "$dtype" --warmup 0 --repeats 1)
      if ! "$python" "$here/transformers_vitpose_bench.py" "${common[@]}" --save-heatmaps "$scratch/t.safetensors" \
             >/dev/null 2>"$scratch/err" ||
         ! "$bin" "${common[@]}" --save-heatmaps "$scratch/g.safetensors" >/dev/null 2>"$scratch/err"; then
        echo "$model batch $batch $dtype: failed: $(grep -m1 -E 'Error|error' "$scratch/err" || head -1 "$scratch/err")"
        status=1
        continue
      fi
      "$python" - "$scratch/t.safetensors" "$scratch/g.safetensors" "$model" "$batch" "$dtype" <<'EOF' || status=1
import sys
from safetensors.torch import load_file
t, g = (load_file(p)['heatmaps'].double() for p in sys.argv[1:3])
assert t.shape == g.shape, f'shapes differ: {tuple(t.shape)} vs {tuple(g.shape)}'
diff = (t - g).abs().max().item()
scale = t.abs().max().item()
tolerance = 1e-3 * max(scale, 1.0) if sys.argv[5] == 'fp32' else 5e-2 * max(scale, 1.0)
print(f'{sys.argv[3]} batch {sys.argv[4]} {sys.argv[5]}: heatmaps {list(t.shape)}, max |transformers| {scale:.4g}, '
      f'max |genzi - transformers| {diff:.3g} ({"ok" if diff <= tolerance else "TOO LARGE"}, tolerance {tolerance:.2g})')
sys.exit(0 if diff <= tolerance else 1)
EOF
    done
  done
  exit "$status"
fi

mkdir -p "$root/results"
out="${out:-$root/results/pose2d-$(date -u +%Y%m%dT%H%M%SZ).jsonl}"
: > "$out"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
for model in ${models//,/ }; do
  for batch in ${batches//,/ }; do
    common=(--model "$root/$model" --batch "$batch" --threads "$threads" --dtype "$dtype" --warmup "$warmup"
            --repeats "$repeats")
    "$python" "$here/transformers_vitpose_bench.py" "${common[@]}" | tee -a "$out" ||
      echo "run.sh: transformers failed on $model batch $batch" >&2
    "$bin" "${common[@]}" | tee -a "$out" || echo "run.sh: genzi failed on $model batch $batch" >&2
  done
done
echo
print_table "$out"
echo
echo "load average before / after: $load_before / $(cut -d' ' -f1-3 /proc/loadavg); results: $out"
