"""AutoencoderKL oracle: tiny random-weight diffusers 0.21.4 VAEs and their outputs for tests/nn/autoencoder_kl_test.cpp.

  make --out DIR
      For each case below, DIR/<case>/ holds
        vae/            AutoencoderKL.save_pretrained(safe_serialization=True): config.json + diffusion_pytorch_model.safetensors
        vae_legacy/     the same weights with the mid-block attentions under their pre-0.14 names
                        (query, key, value, proj_attn), as early Hub uploads of the SD VAEs store them
        reference.safetensors   float32: image [B,3,H,W] in [-1,1], noise (the posterior noise a seeded CPU generator
                        draws), mean, logvar, std, latents = scaling_factor * posterior.sample(generator),
                        decoded = vae.decode(latents / scaling_factor).sample, decoded_mean = decode(mean);
                        and, as bfloat16, the same model cast with .to(torch.bfloat16) on the same inputs cast:
                        mean_bf16, logvar_bf16 (encode(image)), z_bf16 (latents / scaling_factor, cast) and
                        decoded_bf16 (decode(z_bf16)); mean_bf16_exact, logvar_bf16_exact and decoded_bf16_exact,
                        the bfloat16-rounded weights and inputs run in float32 (what a bfloat16 run approximates)

The script checks, and fails otherwise, that diffusers' own sample() with the seeded generator equals mean + std * noise
for the saved noise, and that the legacy-named folder loads in diffusers (_convert_deprecated_attention_blocks) to
the same outputs.

Run it with the oracle venv (scripts/setup-oracles.sh): .venv-oracles/bin/python tests/oracle/vae_oracle.py make --out DIR
"""
import argparse
import os

import torch
from diffusers import AutoencoderKL
from safetensors.torch import load_file, save_file
import diffusers_nan_guard  # noqa: F401,E402  (see its docstring)

# Two structures: SD's layout at small sizes, and one with three blocks, one layer per block, another group count,
# the "swish" spelling, 3 latent channels and a non-default scaling factor (so nothing can be hard-coded).
CASES = {
    'two_blocks': dict(
        config=dict(block_out_channels=[32, 64], layers_per_block=2, norm_num_groups=16, latent_channels=4,
                    down_block_types=['DownEncoderBlock2D'] * 2, up_block_types=['UpDecoderBlock2D'] * 2,
                    act_fn='silu', sample_size=64),
        image_shape=(2, 3, 48, 64), seed=11),
    'three_blocks': dict(
        config=dict(block_out_channels=[16, 32, 32], layers_per_block=1, norm_num_groups=8, latent_channels=3,
                    down_block_types=['DownEncoderBlock2D'] * 3, up_block_types=['UpDecoderBlock2D'] * 3,
                    act_fn='swish', scaling_factor=0.13025, sample_size=32),
        image_shape=(1, 3, 32, 40), seed=12),
}

LEGACY_NAMES = {'to_q': 'query', 'to_k': 'key', 'to_v': 'value', 'to_out.0': 'proj_attn'}


def randomize(model, seed):
    """Non-trivial norms and peaked attention, so that a wrong affine, eps or softmax scale shows."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, parameter in model.named_parameters():
            noise = torch.randn(parameter.shape, generator=generator)
            if 'norm' in name and name.endswith('.weight'):
                parameter.copy_(1.0 + 0.2 * noise)
            elif name.endswith('.bias'):
                parameter.copy_(0.1 * noise)
            elif '.to_q.' in name or '.to_k.' in name:
                parameter.mul_(4.0)


def legacy_file(source, target):
    tensors = load_file(source)
    renamed = {}
    for name, tensor in tensors.items():
        new_name = name
        if '.mid_block.attentions.' in name:
            for current, legacy in LEGACY_NAMES.items():
                if f'.{current}.' in name:
                    new_name = name.replace(f'.{current}.', f'.{legacy}.')
        renamed[new_name] = tensor.contiguous()
    assert sum('.query.' in n for n in renamed) == 4, 'expected 2 attentions x (weight, bias) renamed'
    save_file(renamed, target, metadata={'format': 'pt'})


def outputs(model, image, seed):
    with torch.no_grad():
        posterior = model.encode(image).latent_dist
        sampled = posterior.sample(generator=torch.Generator().manual_seed(seed))
        scaling = model.config.scaling_factor
        latents = scaling * sampled
        decoded = model.decode(latents / scaling).sample
        decoded_mean = model.decode(posterior.mode()).sample
    return dict(mean=posterior.mean, logvar=posterior.logvar, std=posterior.std, latents=latents, decoded=decoded,
                decoded_mean=decoded_mean)


def make_case(out, name, case):
    torch.manual_seed(case['seed'])
    model = AutoencoderKL(**case['config']).eval()
    randomize(model, case['seed'])
    vae_dir = os.path.join(out, name, 'vae')
    legacy_dir = os.path.join(out, name, 'vae_legacy')
    model.save_pretrained(vae_dir, safe_serialization=True)
    os.makedirs(legacy_dir, exist_ok=True)
    with open(os.path.join(vae_dir, 'config.json')) as f:
        config_text = f.read()
    with open(os.path.join(legacy_dir, 'config.json'), 'w') as f:
        f.write(config_text)
    legacy_file(os.path.join(vae_dir, 'diffusion_pytorch_model.safetensors'),
                os.path.join(legacy_dir, 'diffusion_pytorch_model.safetensors'))

    image_generator = torch.Generator().manual_seed(case['seed'] + 100)
    image = torch.rand(case['image_shape'], generator=image_generator) * 2 - 1
    noise_seed = case['seed'] + 200

    reloaded = AutoencoderKL.from_pretrained(vae_dir).eval()
    reference = outputs(reloaded, image, noise_seed)
    # The noise diffusers' DiagonalGaussianDistribution.sample drew: randn_tensor on the CPU generator.
    noise = torch.randn(reference['mean'].shape, generator=torch.Generator().manual_seed(noise_seed))
    manual = reloaded.config.scaling_factor * (reference['mean'] + reference['std'] * noise)
    assert torch.equal(manual, reference['latents']), 'diffusers sample() differs from mean + std * noise'

    legacy = outputs(AutoencoderKL.from_pretrained(legacy_dir).eval(), image, noise_seed)
    for key, value in reference.items():
        assert torch.equal(value, legacy[key]), f'the legacy-named folder gives another {key}'

    tensors = {key: value.contiguous() for key, value in reference.items()}
    model_bf16 = AutoencoderKL.from_pretrained(vae_dir).eval().to(torch.bfloat16)
    with torch.no_grad():
        posterior_bf16 = model_bf16.encode(image.to(torch.bfloat16)).latent_dist
        tensors['mean_bf16'] = posterior_bf16.mean.contiguous()
        tensors['logvar_bf16'] = posterior_bf16.logvar.contiguous()
        scaled = (reference['latents'] / model_bf16.config.scaling_factor).to(torch.bfloat16)
        tensors['z_bf16'] = scaled.contiguous()
        tensors['decoded_bf16'] = model_bf16.decode(scaled).sample.contiguous()
        model_exact = model_bf16.to(torch.float32)
        posterior_exact = model_exact.encode(image.to(torch.bfloat16).float()).latent_dist
        tensors['mean_bf16_exact'] = posterior_exact.mean.contiguous()
        tensors['logvar_bf16_exact'] = posterior_exact.logvar.contiguous()
        tensors['decoded_bf16_exact'] = model_exact.decode(scaled.float()).sample.contiguous()
    tensors['image'] = image.contiguous()
    tensors['noise'] = noise.contiguous()
    save_file(tensors, os.path.join(out, name, 'reference.safetensors'))
    print(name, {key: (tuple(value.shape), round(float(value.abs().max()), 3)) for key, value in tensors.items()})


def main():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest='command', required=True)
    make = sub.add_parser('make')
    make.add_argument('--out', required=True)
    args = parser.parse_args()
    torch.set_num_threads(1)
    for name, case in CASES.items():
        make_case(args.out, name, case)


if __name__ == '__main__':
    main()
