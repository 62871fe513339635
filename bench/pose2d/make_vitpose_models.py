"""Full-size random-weight ViTPose models for bench/pose2d, made with transformers' own classes.

Usage: make_vitpose_models.py [ROOT]   (pose venv: .venv-oracles-pose/bin/python)
ROOT defaults to $GENZI_BENCH_MODELS, else ~/.cache/genzi/bench-models. Writes, with save_pretrained(safe_serialization=True):
  ROOT/vitpose-base-simple/  the layout of usyd-community/vitpose-base-simple: ViT-B (768 wide, 12 layers,
                             12 heads, mlp_ratio 4) on 256×192 with 16×16 patches, simple decoder, 17 COCO keypoints
  ROOT/vitpose-plus-base/    the layout of usyd-community/vitpose-plus-base: the same backbone with 6 experts
                             and 192 part features (ViTPose+), classic decoder, 17 COCO keypoints
These follow transformers' conversion script (convert_vitpose_to_hf.py, get_config): out_indices [12], the rest
VitPoseBackboneConfig's defaults. A folder whose spec.json matches is left as it is, so reruns are free.
"""
import json
import os
import shutil
import sys
from pathlib import Path

import torch
from transformers import VitPoseBackboneConfig, VitPoseConfig, VitPoseForPoseEstimation

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "oracle"))
from vitpose_oracle import randomise  # noqa: E402  (the parity tests' weight scales: heatmaps stay informative)

COCO_KEYPOINTS = ["Nose", "L_Eye", "R_Eye", "L_Ear", "R_Ear", "L_Shoulder", "R_Shoulder", "L_Elbow", "R_Elbow",
                  "L_Wrist", "R_Wrist", "L_Hip", "R_Hip", "L_Knee", "R_Knee", "L_Ankle", "R_Ankle"]

BASE = dict(image_size=[256, 192], patch_size=[16, 16], hidden_size=768, num_hidden_layers=12,
            num_attention_heads=12, mlp_ratio=4, out_indices=[12])

MODELS = {
    "vitpose-base-simple": dict(seed=101, backbone=dict(BASE), use_simple_decoder=True),
    "vitpose-plus-base": dict(seed=202, backbone=dict(BASE, num_experts=6, part_features=192),
                              use_simple_decoder=False),
}


def make(folder, spec):
    config = VitPoseConfig(
        backbone_config=VitPoseBackboneConfig(**spec["backbone"]),
        use_simple_decoder=spec["use_simple_decoder"],
        num_labels=len(COCO_KEYPOINTS),
        id2label=dict(enumerate(COCO_KEYPOINTS)),
        label2id={name: i for i, name in enumerate(COCO_KEYPOINTS)},
    )
    torch.manual_seed(spec["seed"])
    model = randomise(VitPoseForPoseEstimation(config), spec["seed"])
    # Written beside the target and renamed into place: an interrupted run leaves no half folder behind.
    partial = folder.with_name(folder.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    model.save_pretrained(partial, safe_serialization=True)
    (partial / "spec.json").write_text(json.dumps(spec, sort_keys=True))
    shutil.rmtree(folder, ignore_errors=True)
    partial.rename(folder)
    parameters = sum(p.numel() for p in model.parameters())
    print(f"made {folder} ({parameters / 1e6:.1f} M parameters)")


def main():
    root = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("GENZI_BENCH_MODELS") or os.path.expanduser("~/.cache/genzi/bench-models"))
    root.mkdir(parents=True, exist_ok=True)
    for name, spec in MODELS.items():
        folder = root / name
        stamp = folder / "spec.json"
        if stamp.exists() and (folder / "model.safetensors").exists() and \
                json.loads(stamp.read_text()) == json.loads(json.dumps(spec, sort_keys=True)):
            print(f"kept {folder}")
            continue
        make(folder, spec)


if __name__ == "__main__":
    main()
