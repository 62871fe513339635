"""One VitPoseForPoseEstimation forward (transformers 4.48), timed: the reference side of bench/pose2d.

Usage: transformers_vitpose_bench.py --model DIR [--batch B] [--threads N] [--repeats R] [--warmup W]
                                     [--dtype fp32|bf16] [--dataset-index I] [--seed S] [--save-heatmaps FILE]
(pose venv: .venv-oracles-pose/bin/python). Prints one JSON line; genzi_vitpose_bench prints the same fields.
pixel_values are torch.manual_seed(S); torch.randn(B, 3, H, W) in float32, which at::randn reproduces exactly, then
cast to the dtype. dataset_index (every image the same) is passed only to ViTPose+ models, which require it.
"""
import argparse
import json
import os
import resource
import statistics
import sys
import time
from pathlib import Path

TUNABLE = "glibc.malloc.hugetlb=1"
GOMP_SPINCOUNT = "30000"  # genzi::runtime::kOpenMpSpinCount


def ensure_startup_environment():
    """glibc and libgomp read these at start-up; re-exec once with huge pages on and genzi's OpenMP spin count, as
    genzi's runtime::init does, so that both sides run under the same settings (docs: deps-notes §1.2, trap 3)."""
    env = dict(os.environ)
    current = env.get("GLIBC_TUNABLES", "")
    if "glibc.malloc.hugetlb" not in current:
        env["GLIBC_TUNABLES"] = f"{current}:{TUNABLE}" if current else TUNABLE
    if "GOMP_SPINCOUNT" not in env and "OMP_WAIT_POLICY" not in env:
        env["GOMP_SPINCOUNT"] = GOMP_SPINCOUNT
    if env == dict(os.environ) or os.environ.get("GENZI_REEXECED"):
        return
    env["GENZI_REEXECED"] = "1"
    os.execve(sys.executable, [sys.executable] + sys.argv, env)


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", required=True, type=Path)
    parser.add_argument("--batch", type=int, default=1)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--warmup", type=int, default=1)
    parser.add_argument("--dtype", choices=["fp32", "bf16"], default="fp32")
    parser.add_argument("--dataset-index", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--save-heatmaps", type=Path, help="write the last call's heatmaps (float32, safetensors)")
    return parser.parse_args()


def main():
    ensure_startup_environment()
    args = parse_args()
    import torch
    from transformers import VitPoseForPoseEstimation

    torch.set_num_threads(args.threads)
    dtype = {"fp32": torch.float32, "bf16": torch.bfloat16}[args.dtype]

    started = time.perf_counter()
    model = VitPoseForPoseEstimation.from_pretrained(args.model, torch_dtype=dtype).eval()
    load_s = time.perf_counter() - started
    rss_load = peak_rss_mib()

    backbone = model.config.backbone_config
    height, width = backbone.image_size
    torch.manual_seed(args.seed)
    pixels = torch.randn(args.batch, 3, height, width).to(dtype)
    extra = {}
    if backbone.num_experts > 1:
        extra["dataset_index"] = torch.full((args.batch,), args.dataset_index, dtype=torch.long)

    warmup_times, times = [], []
    with torch.no_grad():
        for call in range(args.warmup + args.repeats):
            if call == args.warmup:
                cpu_started = time.process_time()
            started = time.perf_counter()
            heatmaps = model(pixel_values=pixels, **extra).heatmaps
            (times if call >= args.warmup else warmup_times).append(time.perf_counter() - started)
    cpu_per_call = (time.process_time() - cpu_started) / len(times) if times else None
    if args.save_heatmaps:
        from safetensors.torch import save_file
        save_file({"heatmaps": heatmaps.float().contiguous()}, str(args.save_heatmaps))

    print(json.dumps({
        "side": "transformers", "model": args.model.name, "batch": args.batch, "threads": torch.get_num_threads(),
        "dtype": args.dtype, "dataset_index": args.dataset_index if extra else None, "seed": args.seed,
        "load_s": round(load_s, 4), "median_s": round(statistics.median(times), 5) if times else None,
        "times_s": [round(t, 5) for t in times], "warmup_s": [round(t, 5) for t in warmup_times],
        "cpu_s_per_call": round(cpu_per_call, 5) if times else None, "rss_load_mib": round(rss_load, 1),
        "peak_rss_mib": round(peak_rss_mib(), 1), "heatmaps_shape": list(heatmaps.shape),
        "heatmaps_abs_mean": float(heatmaps.float().abs().mean()),
    }), flush=True)


if __name__ == "__main__":
    main()
