"""diffusers 0.21.4's side of bench/nn: one Stable Diffusion measurement per process (oracle venv).

  .venv-oracles/bin/python bench/nn/diffusers_bench.py --model DIR --what unet|vae_encode|vae_decode
      [--dtype fp32|bf16] [--threads N] [--repeats R] [--warmup W] [--latent SIDE] [--seed S] [--nan-guard]

Prints one JSON line (the same fields as genzi_nn_bench) after `warmup` untimed and `repeats` timed calls:
  unet        one UNet2DConditionModel call at batch 2 (classifier-free guidance), sample [2, in_channels, SIDE,
              SIDE], timestep 999, encoder_hidden_states [2, 77, cross_attention_dim]
  vae_encode  AutoencoderKL.encode of a [1, 3, 8·SIDE, 8·SIDE] image to its posterior (mean, logvar, std)
  vae_decode  AutoencoderKL.decode of z [1, 4, SIDE, SIDE] to [1, 3, 8·SIDE, 8·SIDE]
SIDE defaults to 64 (512² images). Inputs are drawn after torch.manual_seed(seed) in float32 in exactly the order
genzi_nn_bench draws them with at::manual_seed, so both sides compute on the same numbers (out_abs_mean compares
the outputs). bf16 means the weights are loaded as bfloat16 (from_pretrained(torch_dtype=torch.bfloat16)) and the
inputs are cast to bfloat16: no autocast, the same as genzi's bf16 load.

diffusers runs as shipped on torch 1.13: AttnProcessor (no scaled_dot_product_attention), no slicing, no tiling.
--nan-guard installs tests/oracle/diffusers_nan_guard.py (the baddbmm(beta=0) garbage fix the parity tests use);
without it an output can now and then contain NaN (reported as finite=false), which does not change the timing.
Memory (MiB, whole process): peak_rss_load_mib = ru_maxrss after loading (without `accelerate`, which the venv
lacks, diffusers builds a randomly initialised model and then copies the checkpoint into it, so loading peaks at
about twice the weights); rss_after_load_mib = VmRSS then; run_peak_rss_mib = VmHWM of the input drawing and the
calls alone (reset through /proc/self/clear_refs after loading); peak_rss_mib = the whole run's peak (the reset
also lowers ru_maxrss, hence the max with the value read before it).
"""
import argparse
import json
import os
import resource
import statistics
import sys
import time

HUGETLB = 'glibc.malloc.hugetlb=1'
GOMP_SPINCOUNT = '30000'  # genzi::runtime::kOpenMpSpinCount


def ensure_startup_environment():
    """glibc and libgomp read these at start-up: re-exec with them, as genzi::runtime::ensure_startup_environment
    does, so that both sides run under the same settings."""
    env = dict(os.environ)
    current = env.get('GLIBC_TUNABLES', '')
    if 'glibc.malloc.hugetlb' not in current:
        env['GLIBC_TUNABLES'] = f'{current}:{HUGETLB}' if current else HUGETLB
    if 'GOMP_SPINCOUNT' not in env and 'OMP_WAIT_POLICY' not in env:
        env['GOMP_SPINCOUNT'] = GOMP_SPINCOUNT
    if env == dict(os.environ) or os.environ.get('GENZI_REEXECED'):
        return
    env['GENZI_REEXECED'] = '1'
    os.execve(sys.executable, [sys.executable] + sys.argv, env)


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def status_mib(field):
    """VmRSS / VmHWM from /proc/self/status, MiB."""
    with open('/proc/self/status') as f:
        for line in f:
            if line.startswith(field + ':'):
                return int(line.split()[1]) / 1024.0
    return None


def reset_peak_rss():
    """Writing 5 to clear_refs resets VmHWM, so the peak of the calls alone can be read afterwards."""
    try:
        with open('/proc/self/clear_refs', 'w') as f:
            f.write('5')
        return True
    except OSError:
        return False


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--model', required=True, help='a StableDiffusionInpaintPipeline folder')
    parser.add_argument('--what', required=True, choices=['unet', 'vae_encode', 'vae_decode'])
    parser.add_argument('--dtype', default='fp32', choices=['fp32', 'bf16'])
    parser.add_argument('--threads', type=int, default=2)
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--warmup', type=int, default=1)
    parser.add_argument('--latent', type=int, default=64, help='latent side (image side / 8)')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--nan-guard', action='store_true')
    args = parser.parse_args()
    if args.repeats < 1 or args.warmup < 0 or args.threads < 1 or args.latent < 1:
        parser.error('--repeats, --threads and --latent must be >= 1 and --warmup >= 0')
    return args


def main():
    args = parse_args()
    ensure_startup_environment()
    import torch
    from diffusers import AutoencoderKL, UNet2DConditionModel
    if args.nan_guard:
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'tests', 'oracle'))
        import diffusers_nan_guard  # noqa: F401

    torch.set_num_threads(args.threads)
    dtype = torch.bfloat16 if args.dtype == 'bf16' else torch.float32
    side = args.latent

    start = time.perf_counter()
    if args.what == 'unet':
        model = UNet2DConditionModel.from_pretrained(os.path.join(args.model, 'unet'), torch_dtype=dtype).eval()
    else:
        model = AutoencoderKL.from_pretrained(os.path.join(args.model, 'vae'), torch_dtype=dtype).eval()
    load_s = time.perf_counter() - start
    rss_load = peak_rss_mib()
    rss_after_load = status_mib('VmRSS')
    peak_reset = reset_peak_rss()

    torch.manual_seed(args.seed)
    if args.what == 'unet':
        config = model.config
        sample = torch.randn(2, config.in_channels, side, side).to(dtype)
        context = torch.randn(2, 77, config.cross_attention_dim).to(dtype)
        inputs = f'sample {list(sample.shape)}, t 999, context {list(context.shape)}'

        def call():
            return model(sample, 999, encoder_hidden_states=context).sample
    elif args.what == 'vae_encode':
        image = (torch.rand(1, 3, 8 * side, 8 * side) * 2 - 1).to(dtype)
        inputs = f'image {list(image.shape)}'

        def call():
            return model.encode(image).latent_dist.mean
    else:
        z = torch.randn(1, model.config.latent_channels, side, side).to(dtype)
        inputs = f'z {list(z.shape)}'

        def call():
            return model.decode(z).sample

    times = []
    with torch.no_grad():
        for i in range(args.warmup + args.repeats):
            begin = time.perf_counter()
            out = call()
            elapsed = time.perf_counter() - begin
            if i >= args.warmup:
                times.append(elapsed)
    values = out.float()
    print(json.dumps({
        'side': 'diffusers', 'model': os.path.basename(os.path.normpath(args.model)), 'what': args.what,
        'dtype': args.dtype, 'threads': torch.get_num_threads(), 'latent': side, 'inputs': inputs,
        'output': list(out.shape), 'repeats': len(times), 'median_s': statistics.median(times) if times else None,
        'min_s': min(times) if times else None, 'times_s': times, 'load_s': load_s,
        'peak_rss_load_mib': rss_load, 'rss_after_load_mib': rss_after_load,
        'run_peak_rss_mib': status_mib('VmHWM') if peak_reset else None, 'peak_rss_mib': max(rss_load, peak_rss_mib()),
        'out_abs_mean': values.abs().mean().item(), 'finite': bool(torch.isfinite(values).all().item()),
        'hugetlb': 'glibc.malloc.hugetlb' in os.environ.get('GLIBC_TUNABLES', ''),
        'gomp_spincount': os.environ.get('GOMP_SPINCOUNT', 'default')}), flush=True)


if __name__ == '__main__':
    main()
