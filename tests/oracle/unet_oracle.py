"""UNet2DConditionModel oracle: tiny random-weight diffusers UNets with the Stable Diffusion inpainting block
structure, and their outputs, for tests/nn/unet_2d_condition_test.cpp.

  unet_oracle.py --out DIR

writes, for each case NAME in (sd15, sd2):
  DIR/NAME/config.json + DIR/NAME/diffusion_pytorch_model.safetensors   (save_pretrained, safe_serialization)
  DIR/NAME_io.safetensors   float32 inputs and diffusers 0.21.4 outputs:
      sample [B, 9, h, w], timestep (int64: 0-d for sd15, one per batch entry for sd2),
      encoder_hidden_states [B, 77, ctx], out [B, 4, h, w];
      sample_odd / out_odd: a latent size not divisible by the upsampling factor (same timestep and text);
          sd15's is 34×38, at least nn::WinogradThresholds' 32², so its first level's 3×3 convolutions take genzi's
          Winograd path (on sides that are not multiples of its 4×4 tiles);
      map.K [B, side², 77]: the cross-attention probabilities, averaged over heads, of the K-th attn2 call whose
      query count is side² (side = the int64 scalar "tokens_side"), in forward order;
      out_odd_bf16: out_odd's model and inputs in bfloat16 (weights cast with .to(torch.bfloat16), inputs cast, no
          autocast), as bfloat16. The odd sizes give every attention product at least 400 multiply-adds per matrix:
          below that, torch 1.13's CPU baddbmm sums bfloat16 in bfloat16 instead of float32 (no SD size is that
          small; genzi always sums in float32).
      out_odd_bf16_exact: the same bfloat16-rounded weights and inputs run in float32, what both sides' bfloat16
          runs approximate (tests/nn/bfloat16_parity.h).

sd15: 4 levels (CrossAttnDown ×3 + Down), layers_per_block 2, attention_head_dim one int (a head count),
      1×1-conv projections. sd2: 3 levels, layers_per_block 1, attention_head_dim a list, linear projections,
      two transformer layers on the middle level.
"""
import argparse
import copy
import os

import torch
from diffusers import UNet2DConditionModel
from diffusers.models.attention_processor import AttnProcessor
from safetensors.torch import save_file
import diffusers_nan_guard  # noqa: F401,E402  (see its docstring)
from attention_capture import CaptureProcessor  # noqa: E402

CASES = {
    "sd15": dict(
        config=dict(
            sample_size=16, in_channels=9, out_channels=4,
            down_block_types=["CrossAttnDownBlock2D", "CrossAttnDownBlock2D", "CrossAttnDownBlock2D", "DownBlock2D"],
            up_block_types=["UpBlock2D", "CrossAttnUpBlock2D", "CrossAttnUpBlock2D", "CrossAttnUpBlock2D"],
            block_out_channels=[32, 64, 64, 64], layers_per_block=2, attention_head_dim=4, cross_attention_dim=24,
            norm_num_groups=8, use_linear_projection=False, flip_sin_to_cos=True, freq_shift=0,
        ),
        size=(16, 16), odd_size=(34, 38), side=8, timestep=torch.tensor(981, dtype=torch.int64), batch=2,
    ),
    "sd2": dict(
        config=dict(
            sample_size=16, in_channels=9, out_channels=4,
            down_block_types=["CrossAttnDownBlock2D", "CrossAttnDownBlock2D", "DownBlock2D"],
            up_block_types=["UpBlock2D", "CrossAttnUpBlock2D", "CrossAttnUpBlock2D"],
            block_out_channels=[32, 64, 64], layers_per_block=1, attention_head_dim=[2, 4, 4], cross_attention_dim=32,
            norm_num_groups=16, use_linear_projection=True, transformer_layers_per_block=[1, 2, 1],
            flip_sin_to_cos=True, freq_shift=0,
        ),
        size=(16, 16), odd_size=(7, 9), side=8, timestep=torch.tensor([999, 17], dtype=torch.int64), batch=2,
    ),
}


def randomize(model, generator):
    # Default init keeps the weights' scale; norms and biases get noise so that every tensor matters.
    with torch.no_grad():
        for _, p in model.named_parameters():
            if p.dim() <= 1:
                p.add_(0.2 * torch.randn(p.shape, generator=generator))


def make_case(name, spec, out_dir):
    torch.manual_seed(1234)
    generator = torch.Generator().manual_seed(99)
    model = UNet2DConditionModel(**spec["config"]).eval()
    randomize(model, generator)
    model.save_pretrained(os.path.join(out_dir, name), safe_serialization=True)

    ctx = spec["config"]["cross_attention_dim"]
    batch = spec["batch"]
    sample = torch.randn(batch, 9, *spec["size"], generator=generator)
    sample_odd = torch.randn(batch, 9, *spec["odd_size"], generator=generator)
    text = torch.randn(batch, 77, ctx, generator=generator)
    side = spec["side"]

    store = []
    processors = {}
    for key in model.attn_processors:
        processors[key] = CaptureProcessor(side * side, store) if key.endswith("attn2.processor") else AttnProcessor()
    model.set_attn_processor(processors)
    with torch.no_grad():
        out = model(sample, spec["timestep"], text).sample
        captured = list(store)
        out_odd = model(sample_odd, spec["timestep"], text).sample
    assert captured, "no cross-attention layer at the capture size"

    model_bf16 = copy.deepcopy(model).to(torch.bfloat16)
    model_bf16.set_attn_processor(AttnProcessor())
    with torch.no_grad():
        out_odd_bf16 = model_bf16(sample_odd.to(torch.bfloat16), spec["timestep"], text.to(torch.bfloat16)).sample
        model_exact = copy.deepcopy(model_bf16).to(torch.float32)
        out_odd_bf16_exact = model_exact(sample_odd.to(torch.bfloat16).float(), spec["timestep"],
                                         text.to(torch.bfloat16).float()).sample

    tensors = {
        "sample": sample, "sample_odd": sample_odd, "encoder_hidden_states": text,
        "timestep": spec["timestep"].clone(), "out": out, "out_odd": out_odd,
        "tokens_side": torch.tensor(side, dtype=torch.int64), "out_odd_bf16": out_odd_bf16.contiguous(),
        "out_odd_bf16_exact": out_odd_bf16_exact.contiguous(),
    }
    for k, m in enumerate(captured):
        tensors[f"map.{k}"] = m.contiguous()
    save_file(tensors, os.path.join(out_dir, f"{name}_io.safetensors"))
    print(name, "maps:", len(captured), "out:", tuple(out.shape), "odd:", tuple(out_odd.shape))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    torch.set_num_threads(1)
    for name, spec in CASES.items():
        make_case(name, spec, args.out)


if __name__ == "__main__":
    main()
