"""Scheduler oracle: diffusers 0.21.4 DPMSolverMultistepScheduler and DDIMScheduler runs for the C++ parity test
(tests/nn/scheduler_test.cpp).

  scheduler_oracle.py --out DIR [--seed S]

writes
  DIR/<case>/scheduler/scheduler_config.json   the config of each case; most are the PNDM-style config the Stable
                                               Diffusion folders ship (docs model-facts §1.6) with a few fields changed
  DIR/inputs.safetensors     sample (2,4,8,8), model_outputs (50,2,4,8,8), noise (50,2,4,8,8) for DDIM eta > 0,
                             original and add_noise_noise (4,4,8,8), add_noise_timesteps (4,) int64; float32, seeded
  DIR/<case>_<kind>.safetensors
                             timesteps_<N> (int64) for every N of the case; prev_<N> (N_t,2,4,8,8): every step's
                             prev_sample when stepping the sample with model_outputs[i] at step i; prev_fp16_<N>: the
                             same run in float16; add_noise (4,4,8,8)
  DIR/cases.json             [{name, kind, config, steps, timesteps_only, rejected, fp16_steps, eta}]; rejected: the N
                             whose timesteps reach num_train_timesteps (DDIM leading with steps_offset 1 at N=1000)

Each scheduler is built the way pipelines build it: the class the file names loads the folder (from_pretrained), then
`Target.from_config(loaded.config)`; so the fields of the file are taken over and the target's defaults fill the rest.
"""
import argparse
import json
import os

import diffusers
import torch
from safetensors.torch import save_file

# The SD2 scheduler config (model-facts §1.6): a PNDM config with no timestep_spacing.
SD_CONFIG = {
    "_class_name": "PNDMScheduler",
    "_diffusers_version": "0.8.0",
    "beta_end": 0.012,
    "beta_schedule": "scaled_linear",
    "beta_start": 0.00085,
    "clip_sample": False,
    "num_train_timesteps": 1000,
    "prediction_type": "epsilon",
    "set_alpha_to_one": False,
    "skip_prk_steps": True,
    "steps_offset": 1,
    "trained_betas": None,
}

KINDS = {"dpm_solver_multistep": diffusers.DPMSolverMultistepScheduler, "ddim": diffusers.DDIMScheduler}
BOTH = ["dpm_solver_multistep", "ddim"]
DPM = ["dpm_solver_multistep"]
DDIM = ["ddim"]


def sd(**changes):
    config = dict(SD_CONFIG)
    config.update(changes)
    return config


def trained_betas():
    # Some smooth, non-standard betas, so the table comes from the list and not from beta_schedule.
    n = 1000
    return [0.0005 + 0.015 * (i / (n - 1)) ** 1.5 for i in range(n)]


# name, config, kinds, steps (stepped runs), timesteps only, fp16 steps, eta (DDIM)
CASES = [
    ("sd", sd(), BOTH, [1, 2, 3, 10, 20, 25, 30, 50], [999, 1000], [10], 0.0),
    ("sd15", {k: v for k, v in SD_CONFIG.items() if k != "prediction_type"}, BOTH, [25], [], [], 0.0),
    ("sd_v", sd(prediction_type="v_prediction"), BOTH, [10, 25], [], [], 0.0),
    ("sd_leading", sd(timestep_spacing="leading"), BOTH, [1, 3, 10, 25, 50], [999], [], 0.0),
    ("sd_trailing", sd(timestep_spacing="trailing"), BOTH, [1, 3, 7, 10, 25, 50], [999, 1000], [], 0.0),
    ("dpm_order3", sd(solver_order=3), DPM, [3, 10, 25], [], [], 0.0),
    ("dpm_order1", sd(solver_order=1), DPM, [10], [], [], 0.0),
    ("dpm_heun", sd(solver_type="heun"), DPM, [10, 25], [], [], 0.0),
    ("dpm_noise", sd(algorithm_type="dpmsolver"), DPM, [10, 25], [], [], 0.0),
    ("dpm_noise_heun", sd(algorithm_type="dpmsolver", solver_type="heun", prediction_type="v_prediction"), DPM, [10], [], [], 0.0),
    ("dpm_noise_order3", sd(algorithm_type="dpmsolver", solver_order=3, prediction_type="sample"), DPM, [10], [], [], 0.0),
    ("dpm_karras", sd(use_karras_sigmas=True), DPM, [1, 10, 25, 50], [999, 1000], [], 0.0),
    ("dpm_no_lower_order_final", sd(lower_order_final=False), DPM, [10], [], [], 0.0),
    ("dpm_sample", sd(prediction_type="sample"), DPM, [10], [], [], 0.0),
    ("dpm_deis_aliases", sd(algorithm_type="deis", solver_type="logrho"), DPM, [10], [], [], 0.0),
    ("dpm_cosine", {"_class_name": "DPMSolverMultistepScheduler", "beta_schedule": "squaredcos_cap_v2",
                    "lambda_min_clipped": -5.1, "prediction_type": "v_prediction"}, DPM, [10, 25], [1000], [], 0.0),
    ("linear", {"_class_name": "DPMSolverMultistepScheduler", "beta_schedule": "linear"}, BOTH, [10, 25], [], [], 0.0),
    ("ddim_eta", sd(), DDIM, [10, 25], [], [10], 0.7),
    ("ddim_linspace", sd(timestep_spacing="linspace"), DDIM, [1, 10, 50], [999, 1000], [], 0.0),
    ("ddim_rescale", {"_class_name": "DDIMScheduler", "beta_schedule": "scaled_linear", "beta_start": 0.00085,
                      "beta_end": 0.012, "rescale_betas_zero_snr": True, "timestep_spacing": "trailing",
                      "prediction_type": "v_prediction", "clip_sample": True, "clip_sample_range": 1.5,
                      "set_alpha_to_one": True}, DDIM, [10, 25], [], [], 0.0),
    ("trained", sd(trained_betas=trained_betas()), BOTH, [10], [], [], 0.0),
]


def build(config_dir, kind):
    with open(os.path.join(config_dir, "scheduler", "scheduler_config.json")) as f:
        class_name = json.load(f)["_class_name"]
    loaded = getattr(diffusers, class_name).from_pretrained(config_dir, subfolder="scheduler")
    return KINDS[kind].from_config(loaded.config)


def run(scheduler, steps, inputs, eta, dtype):
    scheduler.set_timesteps(steps)
    x = inputs["sample"].to(dtype)
    out = []
    for i, t in enumerate(scheduler.timesteps):
        model_output = inputs["model_outputs"][i].to(dtype)
        if isinstance(scheduler, diffusers.DDIMScheduler) and eta > 0:
            x = scheduler.step(model_output, t, x, eta=eta, variance_noise=inputs["noise"][i].to(dtype)).prev_sample
        else:
            x = scheduler.step(model_output, t, x).prev_sample
        assert x.dtype == dtype, (x.dtype, dtype)
        out.append(x)
    return torch.stack(out).contiguous()


def self_checks(out):
    # Anchors from the docs (model-facts §1.9, reference-spec §4.1), so a wrong oracle set-up fails here.
    sd_dpm = build(os.path.join(out, "sd"), "dpm_solver_multistep")
    assert sd_dpm.config.timestep_spacing == "linspace" and sd_dpm.config.steps_offset == 1
    sd_dpm.set_timesteps(25)
    assert sd_dpm.timesteps.tolist()[:14] == [999, 959, 919, 879, 839, 799, 759, 719, 679, 639, 599, 559, 519, 480]
    sd_dpm.set_timesteps(50)
    assert sd_dpm.timesteps.tolist()[24:27] == [519, 500, 480] and sd_dpm.timesteps.tolist()[-1] == 20
    sd_dpm.set_timesteps(30)
    assert 499 in sd_dpm.timesteps.tolist()
    sd_ddim = build(os.path.join(out, "sd"), "ddim")
    assert sd_ddim.config.timestep_spacing == "leading" and not sd_ddim.config.clip_sample
    assert not sd_ddim.config.set_alpha_to_one


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    generator = torch.Generator().manual_seed(args.seed)
    inputs = {
        "sample": torch.randn(2, 4, 8, 8, generator=generator),
        "model_outputs": torch.randn(50, 2, 4, 8, 8, generator=generator),
        "noise": torch.randn(50, 2, 4, 8, 8, generator=generator),
        "original": torch.randn(4, 4, 8, 8, generator=generator),
        "add_noise_noise": torch.randn(4, 4, 8, 8, generator=generator),
        "add_noise_timesteps": torch.tensor([999, 500, 1, 0], dtype=torch.int64),
    }
    save_file(inputs, os.path.join(args.out, "inputs.safetensors"))

    manifest = []
    for name, config, kinds, steps, timesteps_only, fp16_steps, eta in CASES:
        config_dir = os.path.join(args.out, name)
        os.makedirs(os.path.join(config_dir, "scheduler"), exist_ok=True)
        with open(os.path.join(config_dir, "scheduler", "scheduler_config.json"), "w") as f:
            json.dump(config, f, indent=2)
        for kind in kinds:
            scheduler = build(config_dir, kind)
            results = {}
            rejected = []  # N whose timesteps leave the training range: diffusers fails only at step, genzi at once
            for n in sorted(set(steps) | set(timesteps_only) | set(fp16_steps)):
                scheduler.set_timesteps(n)
                if int(scheduler.timesteps.max()) >= scheduler.config.num_train_timesteps:
                    assert n not in steps and n not in fp16_steps
                    rejected.append(n)
                    continue
                results[f"timesteps_{n}"] = scheduler.timesteps.to(torch.int64).contiguous()
            for n in steps:
                results[f"prev_{n}"] = run(scheduler, n, inputs, eta, torch.float32)
            for n in fp16_steps:
                results[f"prev_fp16_{n}"] = run(scheduler, n, inputs, eta, torch.float16)
            results["add_noise"] = scheduler.add_noise(inputs["original"], inputs["add_noise_noise"],
                                                       inputs["add_noise_timesteps"]).contiguous()
            save_file(results, os.path.join(args.out, f"{name}_{kind}.safetensors"))
            manifest.append({"name": name, "kind": kind, "config": os.path.join(config_dir, "scheduler", "scheduler_config.json"),
                             "steps": steps, "timesteps_only": [n for n in timesteps_only if n not in rejected], "rejected": rejected, "fp16_steps": fp16_steps, "eta": eta})
    self_checks(args.out)
    with open(os.path.join(args.out, "cases.json"), "w") as f:
        json.dump(manifest, f, indent=2)


if __name__ == "__main__":
    main()
