#!/usr/bin/env bash
# Stable Diffusion speed and memory, genzi against diffusers 0.21.4 on the same libtorch, in one run.
#
#   bench/nn/run.sh [--threads N] [--repeats R] [--warmup W] [--latent SIDE] [--models sd2,sd15]
#                   [--cases unet:fp32,unet:bf16,vae_encode:fp32,vae_decode:fp32] [--inpaint] [--inpaint-dtype fp32|bf16]
#                   [--inpaint-steps N]
#                   [--bin PATH] [--root DIR] [--out FILE.jsonl]
#   bench/nn/run.sh --table FILE.jsonl      # print the table of an earlier run again
#
# (a) makes the random-weight model folders if missing (bench/nn/make_sd_models.py; ROOT = --root, else
#     $GENZI_BENCH_MODELS, else ~/.cache/genzi/bench-models; about 9.5 GB), (b) for each model and case runs
#     diffusers_bench.py, then genzi_nn_bench, each in a fresh process with the same threads, inputs and dtype,
#     and prints both times, genzi/diffusers and both peak RSS, (c) with --inpaint adds one genzi 50-step
#     dynamic-mask inpainting run per model. Every JSON line goes to --out (default ROOT/results/nn-<UTC time>.jsonl).
# Defaults: 2 threads, 1 warm-up and 3 timed calls, latent 64 (512² images). Needs an idle machine to mean anything.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
here="$repo/bench/nn"
python="$repo/.venv-oracles/bin/python"
threads=2 repeats=3 warmup=1 latent=64 models=sd2,sd15 inpaint=0 inpaint_dtype=fp32 inpaint_steps=50
cases=unet:fp32,unet:bf16,vae_encode:fp32,vae_decode:fp32
bin="$repo/build/bin/genzi_nn_bench"
root="${GENZI_BENCH_MODELS:-$HOME/.cache/genzi/bench-models}"
out="" table=""

while [[ $# -gt 0 ]]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --latent) latent="$2"; shift 2 ;;
    --models) models="$2"; shift 2 ;;
    --cases) cases="$2"; shift 2 ;;
    --inpaint) inpaint=1; shift ;;
    --inpaint-dtype) inpaint_dtype="$2"; shift 2 ;;
    --inpaint-steps) inpaint_steps="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --root) root="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --table) table="$2"; shift 2 ;;
    -h|--help) sed -n '2,17p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

print_table() {
  "$python" - "$1" <<'EOF'
import json, sys
rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
def mib(r, key):
    v = r.get(key)
    return '—' if v is None else f'{v:,.0f}'
pairs = {}
for r in rows:
    if r['what'] != 'inpaint50':
        pairs.setdefault((r['model'], r['what'], r['dtype'], r['threads'], r['latent']), {})[r['side']] = r
print('| model | what | dtype | threads | diffusers s | genzi s | genzi/diffusers | diffusers peak RSS MiB (whole / calls) '
      '| genzi peak RSS MiB (whole / calls) | outputs \\|x\\| mean d / g |')
print('|---|---|---|---|---|---|---|---|---|---|')
for (model, what, dtype, threads, latent), sides in pairs.items():
    d, g = sides.get('diffusers'), sides.get('genzi')
    ds = f"{d['median_s']:.3f}" if d else 'failed'
    gs = f"{g['median_s']:.3f}" if g else 'failed'
    ratio = f"{g['median_s'] / d['median_s']:.2f}" if d and g else '—'
    dm = f"{mib(d, 'peak_rss_mib')} / {mib(d, 'run_peak_rss_mib')}" if d else '—'
    gm = f"{mib(g, 'peak_rss_mib')} / {mib(g, 'run_peak_rss_mib')}" if g else '—'
    agree = ' / '.join(f"{s['out_abs_mean']:.4g}{'' if s['finite'] else ' (NaN)'}" for s in (d, g) if s)
    shape = f' ({latent}²)' if latent != 64 else ''
    print(f'| {model} | {what}{shape} | {dtype} | {threads} | {ds} | {gs} | {ratio} | {dm} | {gm} | {agree} |')
for r in rows:
    if r['what'] == 'inpaint50':
        print(f"\n{r['model']} genzi inpainting, {r['steps']} steps, {r['dtype']}, {r['threads']} threads, "
              f"{8 * r['latent']}²: total {r['total_s']:.1f} s (first step {r['first_step_s']:.2f} s, median step "
              f"{r['step_median_updating_s']:.2f} s while the mask updates / {r['step_median_frozen_s']:.2f} s after, "
              f"decode {r['decode_s']:.2f} s), {r['mask_changes']} mask changes, peak RSS {r['peak_rss_mib']:,.0f} MiB")
EOF
}

if [[ -n "$table" ]]; then print_table "$table"; exit 0; fi

[[ -x "$bin" ]] || { echo "run.sh: no $bin; build it (ninja -C build genzi_nn_bench) or pass --bin" >&2; exit 1; }
[[ -x "$python" ]] || { echo "run.sh: no oracle venv at $python (scripts/setup-oracles.sh)" >&2; exit 1; }
export GLIBC_TUNABLES="${GLIBC_TUNABLES:+$GLIBC_TUNABLES:}glibc.malloc.hugetlb=1"
export OMP_NUM_THREADS="$threads"
mkdir -p "$root/results"
out="${out:-$root/results/nn-$(date -u +%Y%m%dT%H%M%SZ).jsonl}"
: > "$out"

"$python" "$here/make_sd_models.py" --root "$root" --models "$models"
declare -A folder=([sd2]=sd2-inpainting [sd15]=sd15-inpainting)
common=(--threads "$threads" --repeats "$repeats" --warmup "$warmup" --latent "$latent")

measure() {  # label, command...: one process, its JSON line appended to $out
  local label="$1"; shift
  local start=$SECONDS line
  if line="$("$@" 2> >(grep -v -e accelerate -e '^```' -e '^\.$' -e '^pip install' >&2) | tail -n 1)" && [[ "$line" == "{"* ]]; then
    echo "$line" >> "$out"
    echo "  $label: $((SECONDS - start)) s" >&2
  else
    echo "  $label: FAILED (see above)" >&2
  fi
}

IFS=, read -r -a model_list <<< "$models"
IFS=, read -r -a case_list <<< "$cases"
for model in "${model_list[@]}"; do
  dir="$root/${folder[$model]:?unknown model $model}"
  for case in "${case_list[@]}"; do
    what="${case%%:*}" dtype="${case#*:}"
    echo "$model $what $dtype" >&2
    measure diffusers "$python" "$here/diffusers_bench.py" --model "$dir" --what "$what" --dtype "$dtype" "${common[@]}"
    measure genzi "$bin" --model "$dir" --what "$what" --dtype "$dtype" "${common[@]}"
  done
  if [[ "$inpaint" == 1 ]]; then
    echo "$model inpaint50 $inpaint_dtype" >&2
    measure genzi "$bin" --model "$dir" --what inpaint50 --dtype "$inpaint_dtype" --threads "$threads" --latent "$latent" \
      --steps "$inpaint_steps"
  fi
done

echo "results: $out" >&2
print_table "$out"
