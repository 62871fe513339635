"""Tiny 17-keypoint ViTPose folders for genzi's pose2d loader and `genzi pose2d` command tests
(tests/pose2d/estimator_loader_test.cpp, pose2d_command_test.cpp) and the real-mode pipeline test
(tests/pipeline/generate_real_mode_test.cpp).

Usage: pose2d_models_oracle.py OUT_DIR   (runs in the pose venv: tests/oracle/requirements-pose.txt)

vitpose_oracle.py's models have 3..6 labels, which no keypoint layout has; these have COCO-17's count, so the
loader can name their layout. Random weights, saved by transformers' own save_pretrained:
  OUT_DIR/plain/  plain backbone on 64×48, patch 8, 2 layers, simple decoder; with a preprocessor_config.json
                  (VitPoseImageProcessor at 64×48)
  OUT_DIR/moe/    ViTPose+ backbone (2 experts, part_features 8) on 64×48; no preprocessor_config.json
"""
import sys
from pathlib import Path

import torch
from transformers import VitPoseBackboneConfig, VitPoseConfig, VitPoseForPoseEstimation, VitPoseImageProcessor


def build(folder, seed, **backbone):
    torch.manual_seed(seed)
    config = VitPoseConfig(
        backbone_config=VitPoseBackboneConfig(hidden_size=32, num_attention_heads=4, layer_norm_eps=1e-6,
                                              image_size=[64, 48], patch_size=[8, 8], num_hidden_layers=2,
                                              **backbone),
        num_labels=17, use_simple_decoder=True)
    model = VitPoseForPoseEstimation(config).eval()
    with torch.no_grad():  # spread the heatmaps so that peaks (and scores) differ between keypoints
        for name, parameter in model.named_parameters():
            if parameter.dim() >= 2 and "position_embeddings" not in name:
                parameter.normal_(0.0, 1.0 / (parameter.numel() // parameter.shape[0]) ** 0.5)
    model.save_pretrained(folder, safe_serialization=True)


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    build(out / "plain", 1)
    VitPoseImageProcessor(size={"height": 64, "width": 48}).save_pretrained(out / "plain")
    build(out / "moe", 2, num_experts=2, part_features=8)


if __name__ == "__main__":
    main()
