"""VPoser v2 oracle: an independent numpy forward of V02_05 and realistic checkpoint files for the C++ tests.

human_body_prior's VPoser v2 is not on PyPI (its releases there, up to 0.8.5.0, hold only VPoser v1), so this
script re-derives the network from its description (docs model-facts §5) in numpy float64 and checks its own
layer semantics against torch.nn layers in eval mode. The C++ tests (tests/body/vposer_test.cpp,
tests/body/torch_pickle_test.cpp) drive the sub-commands:

  make    --out DIR [--seed S]
      random V02_05-shaped weights (PyTorch default init ranges, random BatchNorm statistics) saved as
        DIR/vposer.ckpt           a PyTorch-Lightning style torch.save: state_dict with the 26 vp_model.* tensors
                                  (from a real nn.Module, so with _metadata) plus trainer body-model buffers,
                                  epoch, global_step, pytorch-lightning_version, hyper_parameters (nested),
                                  optimizer_states, lr_schedulers and callbacks keyed by classes (PL 1.x)
        DIR/vposer_prefixed.npz   the documented one-line export of that checkpoint (vp_model.* keys)
        DIR/vposer_plain.npz      the same without the prefix
        DIR/forward.npz           inputs z (B,32), pose (B,63) in float32 and the numpy outputs in float64:
                                  pre6d (B,126), matrot (B,21,3,3), aa (B,21,3), mean (B,32), scale (B,32)
        DIR/views.pt + DIR/views_expected.npz
                                  a torch.save of tensors stored as views, transposes, shared storages and every
                                  storage dtype, with their values; DIR/views_cuda.pt as if saved on a GPU
  pickles --out DIR
      DIR/p<protocol>_<case>.pkl pickled with Python's pickle at protocols 2..5 and DIR/expected.txt holding
      '<file> <canonical text>' lines (canon() below) for the C++ pickle reader to reproduce.

Run it with the oracle venv (scripts/setup-oracles.sh): .venv-oracles/bin/python tests/oracle/vposer_oracle.py ...
"""
import argparse
import collections
import os
import pickle
import sys

import numpy as np

LATENT = 32
HIDDEN = 512
JOINTS = 21
POSE = JOINTS * 3
LEAKY = 0.01
BN_EPS = 1e-5


# --- weights -------------------------------------------------------------------------------------------------

def random_weights(rng):
    """The 26 V02_05 tensors (unprefixed names) as float32 / int64 numpy arrays."""
    w = {}

    def linear(name, n_out, n_in):
        bound = 1.0 / np.sqrt(n_in)
        w[name + '.weight'] = rng.uniform(-bound, bound, (n_out, n_in)).astype(np.float32)
        w[name + '.bias'] = rng.uniform(-bound, bound, (n_out,)).astype(np.float32)

    def batch_norm(name, n):
        w[name + '.weight'] = rng.uniform(0.5, 1.5, (n,)).astype(np.float32)
        w[name + '.bias'] = rng.normal(0.0, 0.1, (n,)).astype(np.float32)
        w[name + '.running_mean'] = rng.normal(0.0, 0.3, (n,)).astype(np.float32)
        w[name + '.running_var'] = rng.uniform(0.2, 2.0, (n,)).astype(np.float32)
        w[name + '.num_batches_tracked'] = np.array(int(rng.integers(1, 10**6)), dtype=np.int64)

    batch_norm('encoder_net.1', POSE)
    linear('encoder_net.2', HIDDEN, POSE)
    batch_norm('encoder_net.4', HIDDEN)
    linear('encoder_net.6', HIDDEN, HIDDEN)
    linear('encoder_net.7', HIDDEN, HIDDEN)
    linear('encoder_net.8.mu', LATENT, HIDDEN)
    linear('encoder_net.8.logvar', LATENT, HIDDEN)
    linear('decoder_net.0', HIDDEN, LATENT)
    linear('decoder_net.3', HIDDEN, HIDDEN)
    linear('decoder_net.5', JOINTS * 6, HIDDEN)
    return w


# --- the numpy forward (model-facts §5) ----------------------------------------------------------------------

def np_linear(w, name, x):
    return x @ w[name + '.weight'].astype(np.float64).T + w[name + '.bias'].astype(np.float64)


def np_batch_norm(w, name, x):
    f = lambda k: w[name + '.' + k].astype(np.float64)
    return (x - f('running_mean')) / np.sqrt(f('running_var') + BN_EPS) * f('weight') + f('bias')


def np_leaky(x):
    return np.where(x >= 0, x, LEAKY * x)


def np_softplus(x):
    return np.logaddexp(0.0, x)


def np_decode_6d(w, z):
    x = np_leaky(np_linear(w, 'decoder_net.0', z))
    x = np_leaky(np_linear(w, 'decoder_net.3', x))
    return np_linear(w, 'decoder_net.5', x)


def np_encode(w, pose):
    x = np_batch_norm(w, 'encoder_net.1', pose)
    x = np_leaky(np_linear(w, 'encoder_net.2', x))
    x = np_batch_norm(w, 'encoder_net.4', x)
    x = np_linear(w, 'encoder_net.7', np_linear(w, 'encoder_net.6', x))
    return np_linear(w, 'encoder_net.8.mu', x), np_softplus(np_linear(w, 'encoder_net.8.logvar', x))


def np_6d_to_matrix(x6):
    """(N, 6) -> (N, 3, 3): a row-major 3x2 block, Gram-Schmidt from the first column, b3 = b1 x b2."""
    block = x6.reshape(-1, 3, 2)
    a1, a2 = block[:, :, 0], block[:, :, 1]
    normalize = lambda v: v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-12)
    b1 = normalize(a1)
    b2 = normalize(a2 - np.sum(b1 * a2, axis=1, keepdims=True) * b1)
    b3 = np.cross(b1, b2)
    return np.stack([b1, b2, b3], axis=-1)


def np_matrix_to_axis_angle(r):
    """(N, 3, 3) -> (N, 3), angle in [0, pi]. Skew part and trace, with the rotation axis taken as the
    eigenvector for eigenvalue 1 where the skew part vanishes (angles near pi)."""
    out = np.zeros((r.shape[0], 3))
    for i, m in enumerate(r):
        v = 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])  # sin(angle) * axis
        c = 0.5 * (np.trace(m) - 1.0)
        s = np.linalg.norm(v)
        angle = np.arctan2(s, c)
        if angle < np.pi - 0.1:
            out[i] = v * (angle / s) if s > 1e-12 else v
        else:
            vals, vecs = np.linalg.eigh(0.5 * (m + m.T))
            axis = vecs[:, np.argmax(vals)]
            if np.dot(axis, v) < 0:
                axis = -axis
            out[i] = axis * angle
    return out


# --- torch side ---------------------------------------------------------------------------------------------

def torch_modules():
    import torch
    from torch import nn

    class NormalDistDecoder(nn.Module):
        def __init__(self):
            super().__init__()
            self.mu = nn.Linear(HIDDEN, LATENT)
            self.logvar = nn.Linear(HIDDEN, LATENT)

    class VPoserShape(nn.Module):
        def __init__(self):
            super().__init__()
            self.encoder_net = nn.Sequential(nn.Flatten(), nn.BatchNorm1d(POSE), nn.Linear(POSE, HIDDEN), nn.LeakyReLU(),
                                             nn.BatchNorm1d(HIDDEN), nn.Dropout(0.1), nn.Linear(HIDDEN, HIDDEN),
                                             nn.Linear(HIDDEN, HIDDEN), NormalDistDecoder())
            self.decoder_net = nn.Sequential(nn.Linear(LATENT, HIDDEN), nn.LeakyReLU(), nn.Dropout(0.1),
                                             nn.Linear(HIDDEN, HIDDEN), nn.LeakyReLU(), nn.Linear(HIDDEN, JOINTS * 6))

    class Trainer(nn.Module):
        """Stands for the Lightning module: the model under vp_model, a body model's buffers beside it."""
        def __init__(self):
            super().__init__()
            self.vp_model = VPoserShape()
            self.bm_train = nn.Module()
            self.bm_train.register_buffer('v_template', torch.zeros(10, 3))
            self.bm_train.register_buffer('shapedirs', torch.zeros(10, 3, 4, dtype=torch.float64))
            self.bm_train.register_buffer('f', torch.zeros(6, 3, dtype=torch.int64))

    return torch, Trainer


class ModelCheckpoint:  # PL 1.x keys callback states by the callback's class
    pass


class EarlyStopping:
    pass


class DotDict(dict):  # a foreign dict subclass in the hyper-parameters
    pass


def torch_self_check(torch, trainer, w, z, pose, pre6d, mean, scale):
    """The numpy layers against torch.nn's in eval mode, so the transcription of each layer is checked."""
    vp = trainer.vp_model.eval()
    with torch.no_grad():
        t_pre6d = vp.decoder_net(torch.from_numpy(z)).double().numpy()
        h = vp.encoder_net[:8](torch.from_numpy(pose))
        t_mean = vp.encoder_net[8].mu(h).double().numpy()
        t_scale = torch.nn.functional.softplus(vp.encoder_net[8].logvar(h)).double().numpy()
    for name, a, b in (('pre6d', t_pre6d, pre6d), ('mean', t_mean, mean), ('scale', t_scale, scale)):
        err = np.abs(a - b).max()
        if err > 1e-5:
            sys.exit(f'oracle self-check failed: numpy and torch.nn disagree on {name} by {err}')


def make(out, seed):
    rng = np.random.default_rng(seed)
    w = random_weights(rng)
    torch, Trainer = torch_modules()

    trainer = Trainer()
    sd = trainer.state_dict()
    for name, value in w.items():
        sd['vp_model.' + name].copy_(torch.from_numpy(value))
    trainer.load_state_dict(sd)
    state_dict = trainer.state_dict()  # an OrderedDict with _metadata, as Lightning saves it
    assert sum(k.startswith('vp_model.') for k in state_dict) == 26

    checkpoint = {
        'epoch': 13,
        'global_step': 123456,
        'pytorch-lightning_version': '1.2.10',
        'state_dict': state_dict,
        'hyper_parameters': DotDict({
            'general': {'expr_id': 'V02_05', 'dataset_id': 'V02_03', 'verbosity': 0, 'seed': 2**40},
            'model_params': {'num_neurons': HIDDEN, 'latentD': LATENT},
            'train_parms': {'batch_size': 128, 'num_epochs': 100, 'lr': 1e-3, 'betas': (0.9, 0.999),
                            'loss_weights': [0.005, 1.0, None, True], 'big': 2**70, 'neg': -5},
        }),
        'optimizer_states': [{'state': {0: {'step': 10, 'exp_avg': torch.randn(3), 'exp_avg_sq': torch.rand(3)}},
                              'param_groups': [{'lr': 1e-3, 'betas': (0.9, 0.999), 'eps': 1e-8, 'params': [0, 1]}]}],
        'lr_schedulers': [{'mode': 'min', 'best': float('inf'), 'num_bad_epochs': 0, 'cooldown_counter': 0}],
        'callbacks': {ModelCheckpoint: {'best_model_score': torch.tensor(0.03), 'best_model_path': '/x/V02_05.ckpt'},
                      EarlyStopping: {'wait_count': 3, 'stopped_epoch': 0, 'best_score': torch.tensor(0.029)}},
        'native_amp_scaling_state': None,
    }
    torch.save(checkpoint, os.path.join(out, 'vposer.ckpt'))

    # The documented conversion, applied to the file just written.
    sd = torch.load(os.path.join(out, 'vposer.ckpt'), map_location='cpu')['state_dict']
    np.savez(os.path.join(out, 'vposer_prefixed.npz'), **{k: v.numpy() for k, v in sd.items() if k.startswith('vp_model.')})
    np.savez(os.path.join(out, 'vposer_plain.npz'), **w)

    batch = 8
    z = rng.normal(0.0, 1.0, (batch, LATENT)).astype(np.float32)
    pose = rng.normal(0.0, 0.6, (batch, POSE)).astype(np.float32)
    z64, pose64 = z.astype(np.float64), pose.astype(np.float64)
    pre6d = np_decode_6d(w, z64)
    matrot = np_6d_to_matrix(pre6d.reshape(-1, 6)).reshape(batch, JOINTS, 3, 3)
    aa = np_matrix_to_axis_angle(matrot.reshape(-1, 3, 3)).reshape(batch, JOINTS, 3)
    mean, scale = np_encode(w, pose64)
    torch_self_check(torch, trainer, w, z, pose, pre6d, mean, scale)
    np.savez(os.path.join(out, 'forward.npz'), z=z, pose=pose, pre6d=pre6d, matrot=matrot, aa=aa, mean=mean, scale=scale)

    make_views(torch, out)


def make_views(torch, out):
    base = torch.arange(24, dtype=torch.float32).reshape(4, 6)
    tensors = collections.OrderedDict()
    tensors['base'] = base
    tensors['row_view'] = base[2]                # storage offset 12
    tensors['transposed'] = base.t()             # strides (1, 6)
    tensors['strided'] = base[1:, ::2]           # offset 6, strides (6, 2)
    tensors['scalar'] = torch.tensor(2.5, dtype=torch.float64)
    tensors['empty'] = torch.zeros(0, 3)
    tensors['f64'] = torch.linspace(-1, 1, 5, dtype=torch.float64)
    tensors['f16'] = torch.tensor([0.5, -2.0, 65504.0], dtype=torch.float16)
    tensors['bf16'] = torch.tensor([1.5, -3.0], dtype=torch.bfloat16)
    tensors['i64'] = torch.tensor([-(2**40), 7], dtype=torch.int64)
    tensors['i32'] = torch.tensor([-3, 4], dtype=torch.int32)
    tensors['i16'] = torch.tensor([-300], dtype=torch.int16)
    tensors['i8'] = torch.tensor([-7], dtype=torch.int8)
    tensors['u8'] = torch.tensor([200], dtype=torch.uint8)
    tensors['bool'] = torch.tensor([True, False])
    tensors['parameter'] = torch.nn.Parameter(torch.ones(2, 2))
    tensors['not_a_tensor'] = 'skipped'
    torch.save({'state_dict': tensors, 'meta': {ModelCheckpoint: 1}}, os.path.join(out, 'views.pt'))
    expected = {k: (v.float() if v.dtype in (torch.bfloat16, torch.float16) else v).detach().numpy()
                for k, v in tensors.items() if isinstance(v, torch.Tensor)}
    np.savez(os.path.join(out, 'views_expected.npz'), **expected)
    cuda_variant(os.path.join(out, 'views.pt'), os.path.join(out, 'views_cuda.pt'))


def cuda_variant(src, dst):
    """The same archive as a CUDA machine writes it with torch 1.x (storages torch.cuda.<Type>Storage on 'cuda:0'),
    made by editing data.pkl, since this machine may have no GPU."""
    import zipfile
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, 'w', zipfile.ZIP_STORED) as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename.endswith('/data.pkl'):
                cpu = b'X\x03\x00\x00\x00cpu'
                assert cpu in data and b'ctorch\nFloatStorage\n' in data
                data = data.replace(b'ctorch\n', b'ctorch.cuda\n').replace(cpu, b'X\x06\x00\x00\x00cuda:0')
            zout.writestr(info, data)


# --- pickles ------------------------------------------------------------------------------------------------

def canon(x):
    """The canonical text the C++ test prints for a parsed value (dicts in insertion order)."""
    if x is None:
        return 'None'
    if isinstance(x, bool):
        return 'True' if x else 'False'
    if isinstance(x, int):
        return str(x) if -2**63 <= x < 2**63 else 'bigint'
    if isinstance(x, float):
        return '%.17g' % x
    if isinstance(x, str):
        return 's' + x.encode('utf-8').hex()
    if isinstance(x, bytes):
        return 'b' + x.hex()
    if isinstance(x, tuple):
        return '(' + ','.join(canon(i) for i in x) + ')'
    if isinstance(x, list):
        return '[' + ','.join(canon(i) for i in x) + ']'
    if isinstance(x, dict):
        return '{' + ','.join(canon(k) + ':' + canon(v) for k, v in x.items()) + '}'
    if isinstance(x, (set, frozenset)):
        return 'set{' + ','.join(canon(i) for i in x) + '}'
    raise TypeError(type(x))


def pickles(out):
    shared = [1, 2]
    cases = {
        'scalars': [None, True, False, 0, 255, 256, 65535, 65536, -1, -129, 2**31 - 1, -2**31, 2**31, 2**40, -2**40,
                    2**63 - 1, -2**63, 2**64, -2**70, 0.0, -0.5, 1e300, float('inf'), 3.141592653589793],
        'strings': ['', 'a', 'x' * 300, 'ünïcødé ✓', 'line\nbreak'],
        'tuples': [(), (1,), (1, 2), (1, 2, 3), (1, 2, 3, 4), ((),)],
        'containers': {'list': [1, [2, [3, []]]], 'dict': {'one': {}, 2: 'two'},
                       'ordered': collections.OrderedDict([('b', 1), ('a', 2)]), 'single': {'k': 'v'}},
        'shared': {'a': shared, 'b': shared, 'c': (shared, shared)},
        'big_dict': {f'key{i}': i * 0.5 for i in range(2000)},
        'big_list': list(range(3000)),
    }
    with open(os.path.join(out, 'expected.txt'), 'w') as expected:
        for protocol in (2, 3, 4, 5):
            items = dict(cases)
            if protocol >= 3:
                items['bytes'] = [b'', b'\x00\xff', bytes(300)]
            if protocol >= 4:
                items['sets'] = [{1, 2, 3}, frozenset({'x'})]
            for name, value in items.items():
                file = f'p{protocol}_{name}.pkl'
                with open(os.path.join(out, file), 'wb') as f:
                    pickle.dump(value, f, protocol=protocol)
                expected.write(f'{file} {canon(value)}\n')


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest='command', required=True)
    p = sub.add_parser('make')
    p.add_argument('--out', required=True)
    p.add_argument('--seed', type=int, default=5)
    p = sub.add_parser('pickles')
    p.add_argument('--out', required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.command == 'make':
        make(args.out, args.seed)
    else:
        pickles(args.out)


if __name__ == '__main__':
    main()
