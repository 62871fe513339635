"""Reference outputs for genzi's CLIP networks (src/genzi/nn/clip_*.h) from transformers 4.31.

Usage: clip_oracle.py OUT_DIR

Writes tiny random-weight models with the real config fields, saved by save_pretrained(safe_serialization=True):
  OUT_DIR/text_sd15/  CLIPTextModel, SD1.5 style (quick_gelu)
  OUT_DIR/text_sd2/   CLIPTextModel, SD2 style (gelu, an odd layer count)
  OUT_DIR/clip/       CLIPModel, ViT-B/32 structure at tiny widths, with a preprocessor_config.json and the
                      small real-format tokenizer of clip_tokenizer_oracle.py (openai's layout: pad <|endoftext|>)
and their fixed inputs and outputs (float32) in OUT_DIR/<model>/reference.safetensors; the text models' also
hold the outputs of the same model cast to bfloat16 (`*_bf16`) and the float32 outputs of the bfloat16-rounded
weights (`*_bf16_exact`, what a bfloat16 run approximates; tests/nn/bfloat16_parity.h). The image preprocessing
is checked on OUT_DIR/image_landscape.png and image_portrait.png: preprocessing.safetensors holds PIL's bicubic
resizes and CLIPImageProcessor's pixel values at the default (224) and at the tiny model's (64) settings.
OUT_DIR/clip/score.json is the spec §8.1 score end to end (CLIPTokenizer, CLIPImageProcessor, CLIPModel) of
SCORE_PROMPT and of an over-long prompt on the two images.
"""
import json
import os
import sys
from pathlib import Path

import numpy as np
import torch
from PIL import Image
from safetensors.torch import save_file
from transformers import CLIPConfig, CLIPImageProcessor, CLIPModel, CLIPTextConfig, CLIPTextModel, CLIPTokenizer

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import clip_tokenizer_oracle  # noqa: E402  (its folder builder: the real file layout with a small vocabulary)

VOCAB = 1000
BOS, EOS = 998, 999


def randomise(model, seed):
    """Random weights of unit-ish scale, so that every tensor (LayerNorm affine included) matters."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, parameter in model.named_parameters():
            if name.endswith("logit_scale"):
                parameter.fill_(4.6052)
            elif "layer_norm" in name or "layrnorm" in name or "layernorm" in name:
                base = 1.0 if name.endswith("weight") else 0.0
                parameter.copy_(base + 0.1 * torch.randn(parameter.shape, generator=generator))
            else:
                parameter.copy_(0.2 * torch.randn(parameter.shape, generator=generator))
    return model.eval()


def token_ids(rows, length, pad, seed):
    """BOS, random content, EOS, then pad; one row without EOS tests the plain argmax rule."""
    rng = np.random.default_rng(seed)
    ids = np.full((rows, length), pad, dtype=np.int64)
    for r in range(rows):
        content = int(rng.integers(1, length - 2))
        ids[r, 0] = BOS
        ids[r, 1:1 + content] = rng.integers(0, BOS, content)
        ids[r, 1 + content] = EOS
    ids[-1] = rng.integers(0, BOS, length)  # no BOS/EOS: the first maximum is pooled
    ids[-1, length // 2] = 997
    ids[-1, length // 2 + 3] = 997
    return torch.from_numpy(ids)


def text_model(out, name, seed, hidden_act, layers, hidden, heads, inner, pad):
    config = CLIPTextConfig(vocab_size=VOCAB, hidden_size=hidden, intermediate_size=inner, projection_dim=hidden,
                            num_hidden_layers=layers, num_attention_heads=heads, max_position_embeddings=77,
                            hidden_act=hidden_act, layer_norm_eps=1e-5, bos_token_id=0, pad_token_id=1,
                            eos_token_id=2)
    model = randomise(CLIPTextModel(config), seed)
    folder = out / name
    model.save_pretrained(folder, safe_serialization=True)
    ids = token_ids(4, 77, pad, seed)
    with torch.no_grad():
        result = model(input_ids=ids)
        result_bf16 = model.to(torch.bfloat16)(input_ids=ids)
        # float32 arithmetic on the bfloat16-rounded weights: what both sides' bfloat16 runs approximate.
        result_exact = model.to(torch.float32)(input_ids=ids)
    save_file({"input_ids": ids, "last_hidden_state": result.last_hidden_state.contiguous(),
               "pooler_output": result.pooler_output.contiguous(),
               "last_hidden_state_bf16": result_bf16.last_hidden_state.contiguous(),
               "pooler_output_bf16": result_bf16.pooler_output.contiguous(),
               "last_hidden_state_bf16_exact": result_exact.last_hidden_state.contiguous(),
               "pooler_output_bf16_exact": result_exact.pooler_output.contiguous()}, str(folder / "reference.safetensors"))


def test_image(width, height, seed):
    """Smooth gradients plus noise and a hard edge: every resize weight shows up in the result."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    rgb = np.stack([128 + 100 * np.sin(x / 7.0) * np.cos(y / 11.0), 255 * x / width, 255 * y / height], -1)
    rgb += rng.normal(0, 25, rgb.shape)
    rgb[height // 3:height // 2, width // 4:width // 2] = [250, 5, 40]
    return Image.fromarray(np.clip(rgb, 0, 255).astype(np.uint8), "RGB")


def preprocessing(out, images):
    processor_224 = CLIPImageProcessor()
    processor_64 = CLIPImageProcessor(size={"shortest_edge": 64}, crop_size={"height": 64, "width": 64})
    tensors = {}
    for name, image in images.items():
        image.save(out / f"image_{name}.png")
        w, h = image.size
        for tag, size in (("down", (w * 2 // 3, h * 3 // 5)), ("up", (w * 3 // 2 + 1, h * 4 // 3))):
            resized = np.asarray(image.resize(size, resample=Image.BICUBIC))
            tensors[f"{name}_resize_{tag}"] = torch.from_numpy(resized.copy())
        for tag, processor in (("224", processor_224), ("64", processor_64)):
            tensors[f"{name}_pixels_{tag}"] = processor(images=image, return_tensors="pt").pixel_values[0]
    save_file(tensors, str(out / "preprocessing.safetensors"))
    return processor_64


def clip_model(out, processor, images):
    config = CLIPConfig(
        text_config=dict(vocab_size=VOCAB, hidden_size=32, intermediate_size=64, num_hidden_layers=2,
                         num_attention_heads=4, max_position_embeddings=77, hidden_act="quick_gelu"),
        vision_config=dict(hidden_size=48, intermediate_size=80, num_hidden_layers=3, num_attention_heads=3,
                           image_size=64, patch_size=16, hidden_act="quick_gelu"),
        projection_dim=24)
    model = randomise(CLIPModel(config), 7)
    folder = out / "clip"
    model.save_pretrained(folder, safe_serialization=True)
    processor.save_pretrained(folder)
    ids = token_ids(3, 12, EOS, 8)  # unpadded prompts, as the CLIP score tokenises them
    pixels = torch.cat([processor(images=image, return_tensors="pt").pixel_values for image in images.values()]
                       + [torch.randn(1, 3, 64, 64, generator=torch.Generator().manual_seed(9))])
    with torch.no_grad():
        result = model(input_ids=ids, pixel_values=pixels)
    save_file({"input_ids": ids, "pixel_values": pixels.contiguous(),
               "text_pooler_output": result.text_model_output.pooler_output.contiguous(),
               "image_pooler_output": result.vision_model_output.pooler_output.contiguous(),
               "text_embeds": result.text_embeds.contiguous(), "image_embeds": result.image_embeds.contiguous(),
               "logits_per_image": result.logits_per_image.contiguous()}, str(folder / "reference.safetensors"))
    prompt_scores(model, processor, folder, images)


SCORE_PROMPTS = ["a woman, sitting on a bench", "a man, " + "standing next to the tall window, " * 12 + "waving"]


def prompt_scores(model, processor, folder, images):
    """Spec §8.1: one prompt tokenised unpadded (truncated to 77), the views preprocessed, cosine per view."""
    merges = clip_tokenizer_oracle.train_merges(clip_tokenizer_oracle.WORDS, 200)
    clip_tokenizer_oracle.write_folder(str(folder), merges, "<|endoftext|>")
    tokenizer = CLIPTokenizer.from_pretrained(folder)
    assert tokenizer.vocab_size <= VOCAB
    pixels = processor(images=list(images.values()), return_tensors="pt").pixel_values
    scores = []
    with torch.no_grad():
        image_embeds = model.get_image_features(pixel_values=pixels)
        image_embeds = image_embeds / image_embeds.norm(dim=-1, keepdim=True)
        for prompt in SCORE_PROMPTS:
            ids = tokenizer([prompt], padding=True, truncation=True, return_tensors="pt").input_ids
            text_embeds = model.get_text_features(input_ids=ids)
            text_embeds = text_embeds / text_embeds.norm(dim=-1, keepdim=True)
            cosines = (image_embeds @ text_embeds[0]).tolist()
            scores.append({"prompt": prompt, "input_ids": ids[0].tolist(), "cosines": cosines,
                           "score": float(np.mean(cosines))})
    with open(folder / "score.json", "w", encoding="utf-8") as f:
        json.dump({"images": [f"image_{name}.png" for name in images], "scores": scores}, f, indent=1)


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(0)
    text_model(out, "text_sd15", 1, "quick_gelu", layers=2, hidden=32, heads=4, inner=48, pad=EOS)
    text_model(out, "text_sd2", 2, "gelu", layers=3, hidden=48, heads=3, inner=96, pad=0)
    images = {"landscape": test_image(301, 217, 3), "portrait": test_image(150, 233, 4)}
    processor = preprocessing(out, images)
    clip_model(out, processor, images)


if __name__ == "__main__":
    main()
