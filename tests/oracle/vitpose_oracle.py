"""Reference heatmaps for genzi's ViTPose network (src/genzi/nn/vitpose.h) from transformers 4.48.

Usage: vitpose_oracle.py OUT_DIR   (runs in the pose venv: tests/oracle/requirements-pose.txt)

Writes tiny random-weight VitPoseForPoseEstimation models, built with transformers' own config and model
classes and saved by save_pretrained(safe_serialization=True):
  OUT_DIR/simple/     plain backbone (64×64, patch 8, 3 layers) + simple decoder, last stage
  OUT_DIR/classic/    plain backbone without qkv bias (patch 16, out_indices [1] of 2 layers) + classic decoder
  OUT_DIR/moe/        ViTPose+ backbone (3 experts, part_features 8) on 64×48 + simple decoder, scale_factor 2
  OUT_DIR/nonsquare/  plain backbone on 64×48 with 16×12 patches, mlp_ratio 3, out_features + simple decoder
Each folder's reference.safetensors holds the fixed pixel_values [2, 3, H, W] and the heatmaps (float32);
the MoE folder holds heatmaps_<i> for every dataset index i.
"""
import sys
from pathlib import Path

import torch
from safetensors.torch import save_file
from transformers import VitPoseBackboneConfig, VitPoseConfig, VitPoseForPoseEstimation


def fan_in(name, weight):
    """The inputs one output sums: a stride-2 4×4 deconvolution ([in, out, 4, 4]) sees 2×2 taps per input."""
    if "deconv" in name:
        return weight.shape[0] * 4
    return weight.numel() // weight.shape[0]


def randomise(model, seed):
    """Random weights of moderate scale; norms' affine parameters and BatchNorm's running statistics moved
    off their identity defaults, so that every tensor changes the result."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, parameter in model.named_parameters():
            normal = torch.randn(parameter.shape, generator=generator)
            if "layernorm" in name or "batchnorm" in name:
                base = 1.0 if name.endswith("weight") else 0.0
                parameter.copy_(base + 0.1 * normal)
            elif parameter.dim() >= 2 and "position_embeddings" not in name:
                parameter.copy_(normal / fan_in(name, parameter) ** 0.5)
            else:
                parameter.copy_(0.1 * normal)
        for name, buffer in model.named_buffers():
            if name.endswith("running_mean"):
                buffer.copy_(0.2 * torch.randn(buffer.shape, generator=generator))
            elif name.endswith("running_var"):
                buffer.copy_(0.5 + torch.rand(buffer.shape, generator=generator))
    return model.eval()


def build(out, name, seed, backbone, dataset_indices=None, **head):
    config = VitPoseConfig(backbone_config=VitPoseBackboneConfig(**backbone), **head)
    model = randomise(VitPoseForPoseEstimation(config), seed)
    folder = out / name
    model.save_pretrained(folder, safe_serialization=True)
    height, width = backbone["image_size"]
    pixels = torch.randn((2, 3, height, width), generator=torch.Generator().manual_seed(seed + 1))
    tensors = {"pixel_values": pixels}
    with torch.no_grad():
        if dataset_indices is None:
            tensors["heatmaps"] = model(pixel_values=pixels).heatmaps.contiguous()
        for index in dataset_indices or []:
            chosen = torch.full((2,), index, dtype=torch.long)
            tensors[f"heatmaps_{index}"] = model(pixel_values=pixels, dataset_index=chosen).heatmaps.contiguous()
    save_file(tensors, str(folder / "reference.safetensors"))


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(0)
    common = dict(hidden_size=32, num_attention_heads=4, layer_norm_eps=1e-6)
    build(out, "simple", 10,
          dict(common, image_size=[64, 64], patch_size=[8, 8], num_hidden_layers=3, mlp_ratio=2),
          num_labels=5, use_simple_decoder=True)
    build(out, "classic", 20,
          dict(common, image_size=[64, 64], patch_size=[16, 16], num_hidden_layers=2, qkv_bias=False,
               out_indices=[1]),
          num_labels=4, use_simple_decoder=False)
    build(out, "moe", 30,
          dict(common, image_size=[64, 48], patch_size=[8, 8], num_hidden_layers=2, num_experts=3,
               part_features=8),
          dataset_indices=[0, 1, 2], num_labels=6, use_simple_decoder=True, scale_factor=2)
    build(out, "nonsquare", 40,
          dict(common, image_size=[64, 48], patch_size=[16, 12], num_hidden_layers=2, mlp_ratio=3,
               out_features=["stage2"]),
          num_labels=3, use_simple_decoder=True)


if __name__ == "__main__":
    main()
