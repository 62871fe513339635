"""StableDiffusionInpaintPipeline oracle: a tiny random-weight diffusers 0.21.4 inpainting pipeline and one run of it,
for tests/nn/sd_inpaint_pipeline_test.cpp.

  sd_inpaint_oracle.py --out DIR --prompt TEXT --negative TEXT [--steps N] [--side S]

Writes under DIR:
  pipeline/   StableDiffusionInpaintPipeline.save_pretrained(safe_serialization=True): tokenizer/ (the small real-format
              vocabulary of clip_tokenizer_oracle.py, SD2 pad "!"), text_encoder/ (CLIPTextModel, hidden 32), unet/
              (9 input channels), vae/ (four levels, so vae_scale_factor = 8), scheduler/ (SD's PNDM config)
  reference.safetensors  float32:
      image [1,3,64,64] in [0,1] and mask [64,64] in [0,1] (values on both sides of 0.5), the inputs;
      initial_noise [1,4,8,8], passed as latents=; posterior_noise [1,4,8,8], the randn the VAE posterior sample drew
      from the generator; output [1,3,64,64], the pipeline's output_type="pt" image; latents, the final latents
      (step callback); timesteps [N] int64; maps [N, layers, S*S, 77]: per step, per cross-attention layer whose query
      count is S*S (forward order), the head-averaged probabilities of the conditional half of the CFG batch;
      output_bf16, latents_bf16, posterior_noise_bf16: the same run with the pipeline loaded with
      torch_dtype=torch.bfloat16 (the latents given as initial_noise cast to bfloat16; diffusers draws the posterior
      noise in bfloat16), stored as float32; output_bf16_exact, latents_bf16_exact: what that run approximates, its
      bfloat16-rounded weights, noise and inputs run in float32 (tests/nn/bfloat16_parity.h).
The run: DPMSolverMultistepScheduler.from_config(pipe.scheduler.config), guidance 7.5, N steps, strength 1.
"""
import argparse
import json
import os
import sys

import torch
from diffusers import (AutoencoderKL, DPMSolverMultistepScheduler, PNDMScheduler, StableDiffusionInpaintPipeline,
                       UNet2DConditionModel)
from diffusers.models import vae as diffusers_vae
from diffusers.models.attention_processor import AttnProcessor
from diffusers.utils.torch_utils import randn_tensor
from safetensors.torch import save_file
import diffusers_nan_guard  # noqa: F401,E402  (see its docstring)
from attention_capture import CaptureProcessor  # noqa: E402
from transformers import CLIPTextConfig, CLIPTextModel, CLIPTokenizer

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import clip_tokenizer_oracle  # noqa: E402  (its folder builder: the real file layout with a small vocabulary)

SIZE = 64


def randomize(model, generator, scale=0.2):
    with torch.no_grad():
        for _, p in model.named_parameters():
            if p.dim() <= 1:
                p.add_(scale * torch.randn(p.shape, generator=generator))


def build_pipeline(folder):
    tokenizer_dir = os.path.join(folder, '_tokenizer_source')
    merges = clip_tokenizer_oracle.train_merges(clip_tokenizer_oracle.WORDS, 200)
    clip_tokenizer_oracle.write_folder(tokenizer_dir, merges, '!')
    tokenizer = CLIPTokenizer.from_pretrained(tokenizer_dir)

    torch.manual_seed(4321)
    generator = torch.Generator().manual_seed(5)
    text_encoder = CLIPTextModel(CLIPTextConfig(
        vocab_size=len(tokenizer.get_vocab()), hidden_size=32, intermediate_size=37, num_hidden_layers=2,
        num_attention_heads=4, max_position_embeddings=77, hidden_act='gelu', projection_dim=32)).eval()
    randomize(text_encoder, generator)
    unet = UNet2DConditionModel(
        sample_size=8, in_channels=9, out_channels=4,
        down_block_types=['CrossAttnDownBlock2D', 'CrossAttnDownBlock2D'],
        up_block_types=['CrossAttnUpBlock2D', 'CrossAttnUpBlock2D'],
        block_out_channels=[32, 64], layers_per_block=1, attention_head_dim=[2, 4], cross_attention_dim=32,
        norm_num_groups=8, use_linear_projection=True, flip_sin_to_cos=True, freq_shift=0).eval()
    randomize(unet, generator)
    vae = AutoencoderKL(
        block_out_channels=[8, 8, 16, 16], layers_per_block=1, norm_num_groups=4, latent_channels=4,
        down_block_types=['DownEncoderBlock2D'] * 4, up_block_types=['UpDecoderBlock2D'] * 4, sample_size=SIZE).eval()
    randomize(vae, generator)
    scheduler = PNDMScheduler(beta_start=0.00085, beta_end=0.012, beta_schedule='scaled_linear',
                              num_train_timesteps=1000, set_alpha_to_one=False, skip_prk_steps=True, steps_offset=1,
                              trained_betas=None)
    pipe = StableDiffusionInpaintPipeline(vae=vae, text_encoder=text_encoder, tokenizer=tokenizer, unet=unet,
                                          scheduler=scheduler, safety_checker=None, feature_extractor=None,
                                          requires_safety_checker=False)
    pipe.save_pretrained(os.path.join(folder, 'pipeline'), safe_serialization=True)
    # The real checkpoints' scheduler file predates timestep_spacing (model-facts 1.6), so DPM-Solver's from_config
    # takes its linspace default; 0.21.4's PNDMScheduler would write "leading".
    config_file = os.path.join(folder, 'pipeline', 'scheduler', 'scheduler_config.json')
    with open(config_file) as f:
        config = json.load(f)
    del config['timestep_spacing']
    config['clip_sample'] = False
    with open(config_file, 'w') as f:
        json.dump(config, f, indent=2)
    assert pipe.vae_scale_factor == 8
    return StableDiffusionInpaintPipeline.from_pretrained(os.path.join(folder, 'pipeline'), safety_checker=None,
                                                          requires_safety_checker=False)


def inputs():
    g = torch.Generator().manual_seed(17)
    ys, xs = torch.meshgrid(torch.linspace(0, 1, SIZE), torch.linspace(0, 1, SIZE), indexing='ij')
    image = torch.stack([xs, ys, 0.5 + 0.5 * torch.sin(6 * xs * ys)])[None]
    image = (0.8 * image + 0.2 * torch.rand(image.shape, generator=g)).clamp(0, 1)
    mask = torch.zeros(SIZE, SIZE)
    mask[16:48, 20:52] = 0.7
    mask[16:20, 20:52] = 0.5  # binarised to 1
    mask[44:48, 20:52] = 0.49  # binarised to 0
    mask[0:6, 0:6] = 1.0
    return image, mask


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--out', required=True)
    parser.add_argument('--prompt', required=True)
    parser.add_argument('--negative', required=True)
    parser.add_argument('--steps', type=int, default=10)
    parser.add_argument('--side', type=int, default=4)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    def use_dpm_solver(pipeline):
        pipeline.scheduler = DPMSolverMultistepScheduler.from_config(pipeline.scheduler.config)
        pipeline.set_progress_bar_config(disable=True)

    pipe = build_pipeline(args.out)
    use_dpm_solver(pipe)

    store = []
    processors = {key: CaptureProcessor(args.side * args.side, store, conditional_half=True) if key.endswith('attn2.processor')
                  else AttnProcessor() for key in pipe.unet.attn_processors}
    pipe.unet.set_attn_processor(processors)

    posterior_noise = []
    replayed_noise = []  # when set, the posterior sample uses this noise instead of drawing
    def recording_sample(self, generator=None):
        if replayed_noise:
            sample = replayed_noise[0].to(self.parameters.dtype)
        else:
            sample = randn_tensor(self.mean.shape, generator=generator, device=self.parameters.device,
                                  dtype=self.parameters.dtype)
        posterior_noise.append(sample.clone())
        return self.mean + self.std * sample
    diffusers_vae.DiagonalGaussianDistribution.sample = recording_sample

    final = {}
    def callback(i, t, latents):
        final['latents'] = latents.clone()

    image, mask = inputs()

    def run(pipeline, initial_latents, source=image, source_mask=mask):
        """One inpainting from the given latents: its image, its final latents and the one posterior noise it drew."""
        posterior_noise.clear()
        with torch.no_grad():
            result = pipeline(prompt=args.prompt, negative_prompt=args.negative, image=source,
                              mask_image=source_mask[None, None], height=SIZE, width=SIZE, num_inference_steps=args.steps,
                              guidance_scale=7.5, latents=initial_latents, generator=torch.Generator().manual_seed(11),
                              output_type='pt', callback=callback, callback_steps=1).images
        assert len(posterior_noise) == 1, len(posterior_noise)
        return result, final['latents'], posterior_noise[0]

    initial_noise = torch.randn((1, 4, SIZE // 8, SIZE // 8), generator=torch.Generator().manual_seed(3))
    output, latents, posterior = run(pipe, initial_noise)
    assert pipe.scheduler.config.timestep_spacing == 'linspace'
    assert len(store) % args.steps == 0 and store, len(store)
    layers = len(store) // args.steps
    maps = torch.stack([torch.cat(store[i * layers:(i + 1) * layers]) for i in range(args.steps)])
    inside = ((output > 0.01) & (output < 0.99)).float().mean().item()
    assert inside > 0.3, f'the output is mostly clamped ({inside:.2f} inside); the parity check would be weak'

    # The same run with every component cast to bfloat16 (torch_dtype), from the same noise: diffusers casts the
    # given latents and draws the posterior noise in bfloat16 (recorded as it was drawn).
    pipe_bf16 = StableDiffusionInpaintPipeline.from_pretrained(
        os.path.join(args.out, 'pipeline'), torch_dtype=torch.bfloat16, safety_checker=None,
        requires_safety_checker=False)
    use_dpm_solver(pipe_bf16)
    pipe_bf16.unet.set_attn_processor(AttnProcessor())
    output_bf16, latents_bf16, posterior_bf16 = run(pipe_bf16, initial_noise.to(torch.bfloat16))
    assert posterior_bf16.dtype == torch.bfloat16

    # What the bfloat16 run approximates: its rounded weights, noise and inputs, run in float32.
    pipe_exact = StableDiffusionInpaintPipeline.from_pretrained(
        os.path.join(args.out, 'pipeline'), torch_dtype=torch.bfloat16, safety_checker=None,
        requires_safety_checker=False)
    for component in (pipe_exact.unet, pipe_exact.vae, pipe_exact.text_encoder):
        component.to(torch.float32)
    use_dpm_solver(pipe_exact)
    pipe_exact.unet.set_attn_processor(AttnProcessor())
    replayed_noise.append(posterior_bf16.float())
    def rounded(t):
        return t.to(torch.bfloat16).float()
    output_exact, latents_exact, _ = run(pipe_exact, rounded(initial_noise), rounded(image), rounded(mask))
    replayed_noise.clear()

    save_file({
        'output_bf16': output_bf16.float().contiguous(), 'latents_bf16': latents_bf16.float().contiguous(),
        'posterior_noise_bf16': posterior_bf16.float().contiguous(),
        'output_bf16_exact': output_exact.float().contiguous(), 'latents_bf16_exact': latents_exact.contiguous(),
        'image': image.contiguous(), 'mask': mask.contiguous(), 'initial_noise': initial_noise.contiguous(),
        'posterior_noise': posterior.contiguous(), 'output': output.float().contiguous(),
        'latents': latents.contiguous(), 'timesteps': pipe.scheduler.timesteps.to(torch.int64).contiguous(),
        'maps': maps.contiguous(),
    }, os.path.join(args.out, 'reference.safetensors'))
    print(f'{args.steps} steps, {layers} captured layers per step, {inside:.2f} of the output inside (0, 1)')


if __name__ == '__main__':
    main()
