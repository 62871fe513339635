"""Full-size random-weight Stable Diffusion inpainting pipeline folders for bench/nn (oracle venv).

  .venv-oracles/bin/python bench/nn/make_sd_models.py [--root DIR] [--models sd2,sd15] [--seed S]

Writes ROOT/sd2-inpainting and ROOT/sd15-inpainting (ROOT: --root, else $GENZI_BENCH_MODELS, else
~/.cache/genzi/bench-models), each a StableDiffusionInpaintPipeline.save_pretrained(safe_serialization=True) folder in
float32 with the real checkpoints' unet / vae / text_encoder configs (shared/docs/model-facts.md 1.2-1.4) and their
PNDM scheduler_config.json (1.6). A folder that already exists is complete (it is built under a temporary name
and renamed at the end) and is skipped.

Weights: torch.manual_seed(seed), then the libraries' own constructor initialisation (torch's kaiming-uniform for
conv/linear, ones/zeros for norms, transformers' CLIP normal init). That takes a few seconds per model; speed does
not depend on the values, only on the shapes and dtype.

Tokenizer: NOT the real 49,408-entry CLIP vocabulary (not on this machine) but the small real-format vocabulary of
tests/oracle/clip_tokenizer_oracle.py (byte symbols + 600 learnt merges), with each model's pad token (SD2 "!",
SD1.5 "<|endoftext|>"). Its ids are all below the text encoder's vocab_size 49408. Only the inpaint50 run uses it.

Disk: about 5.2 GB (SD2) + 4.3 GB (SD1.5).
"""
import argparse
import json
import os
import shutil
import sys
import time

import torch
from diffusers import AutoencoderKL, PNDMScheduler, StableDiffusionInpaintPipeline, UNet2DConditionModel
from transformers import CLIPTextConfig, CLIPTextModel, CLIPTokenizer

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', '..', 'tests', 'oracle'))
import clip_tokenizer_oracle  # noqa: E402  (the small real-format tokenizer folder)

UNET_COMMON = dict(
    sample_size=64, in_channels=9, out_channels=4, center_input_sample=False, flip_sin_to_cos=True, freq_shift=0,
    down_block_types=['CrossAttnDownBlock2D'] * 3 + ['DownBlock2D'],
    up_block_types=['UpBlock2D'] + ['CrossAttnUpBlock2D'] * 3,
    block_out_channels=[320, 640, 1280, 1280], layers_per_block=2, downsample_padding=1, mid_block_scale_factor=1,
    act_fn='silu', norm_num_groups=32, norm_eps=1e-5)

VAE = dict(
    in_channels=3, out_channels=3, latent_channels=4, block_out_channels=[128, 256, 512, 512], layers_per_block=2,
    down_block_types=['DownEncoderBlock2D'] * 4, up_block_types=['UpDecoderBlock2D'] * 4, act_fn='silu',
    norm_num_groups=32, sample_size=512, scaling_factor=0.18215)

SCHEDULER_COMMON = {
    '_class_name': 'PNDMScheduler', 'beta_end': 0.012, 'beta_schedule': 'scaled_linear', 'beta_start': 0.00085,
    'clip_sample': False, 'num_train_timesteps': 1000, 'set_alpha_to_one': False, 'skip_prk_steps': True,
    'steps_offset': 1, 'trained_betas': None}

MODELS = {
    'sd2': dict(
        folder='sd2-inpainting',
        unet=dict(attention_head_dim=[5, 10, 20, 20], cross_attention_dim=1024, use_linear_projection=True),
        text=dict(hidden_size=1024, intermediate_size=4096, num_attention_heads=16, num_hidden_layers=23,
                  hidden_act='gelu', projection_dim=512),
        pad_token='!',
        # The SD2 file (diffusers 0.8 era) says epsilon; neither has timestep_spacing.
        scheduler=dict(SCHEDULER_COMMON, _diffusers_version='0.8.0', prediction_type='epsilon')),
    'sd15': dict(
        folder='sd15-inpainting',
        unet=dict(attention_head_dim=8, cross_attention_dim=768, use_linear_projection=False),
        text=dict(hidden_size=768, intermediate_size=3072, num_attention_heads=12, num_hidden_layers=12,
                  hidden_act='quick_gelu', projection_dim=768),
        pad_token='<|endoftext|>',
        scheduler=dict(SCHEDULER_COMMON, _diffusers_version='0.6.0')),
}


def default_root():
    return os.environ.get('GENZI_BENCH_MODELS') or os.path.expanduser('~/.cache/genzi/bench-models')


def build(name, spec, root, seed):
    final = os.path.join(root, spec['folder'])
    if os.path.isfile(os.path.join(final, 'model_index.json')):
        print(f'{name}: {final} exists, skipped', flush=True)
        return final
    work = final + '.partial'
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    start = time.time()

    tokenizer_source = os.path.join(work, '_tokenizer_source')
    merges = clip_tokenizer_oracle.train_merges(clip_tokenizer_oracle.WORDS, clip_tokenizer_oracle.MERGE_COUNT)
    clip_tokenizer_oracle.write_folder(tokenizer_source, merges, spec['pad_token'])
    tokenizer = CLIPTokenizer.from_pretrained(tokenizer_source)

    torch.manual_seed(seed)
    with torch.no_grad():
        text_encoder = CLIPTextModel(CLIPTextConfig(
            vocab_size=49408, max_position_embeddings=77, layer_norm_eps=1e-5, **spec['text'])).eval()
        unet = UNet2DConditionModel(**UNET_COMMON, **spec['unet']).eval()
        vae = AutoencoderKL(**VAE).eval()
    scheduler = PNDMScheduler(beta_start=0.00085, beta_end=0.012, beta_schedule='scaled_linear',
                              num_train_timesteps=1000, set_alpha_to_one=False, skip_prk_steps=True, steps_offset=1)
    pipe = StableDiffusionInpaintPipeline(vae=vae, text_encoder=text_encoder, tokenizer=tokenizer, unet=unet,
                                          scheduler=scheduler, safety_checker=None, feature_extractor=None,
                                          requires_safety_checker=False)
    built = time.time()
    pipe.save_pretrained(work, safe_serialization=True)
    shutil.rmtree(tokenizer_source)
    # The scheduler file as the checkpoints ship it (diffusers 0.21 would add timestep_spacing "leading").
    with open(os.path.join(work, 'scheduler', 'scheduler_config.json'), 'w') as f:
        json.dump(spec['scheduler'], f, indent=2)

    params = {part: sum(p.numel() for p in model.parameters())
              for part, model in (('unet', unet), ('vae', vae), ('text_encoder', text_encoder))}
    os.rename(work, final)
    print(f'{name}: {final} built in {built - start:.1f} s, saved in {time.time() - built:.1f} s; parameters '
          + ', '.join(f'{k} {v / 1e6:.1f} M' for k, v in params.items()), flush=True)
    return final


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--root', default=default_root())
    parser.add_argument('--models', default='sd2,sd15', help='comma-separated subset of ' + ','.join(MODELS))
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args()
    os.makedirs(args.root, exist_ok=True)
    for name in args.models.split(','):
        if name not in MODELS:
            parser.error(f'unknown model {name!r}; expected one of {", ".join(MODELS)}')
        build(name, MODELS[name], args.root, args.seed)


if __name__ == '__main__':
    main()
