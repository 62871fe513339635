"""SMPL-X parity oracle: smplx 0.1.28 run on a synthetic model with the real SMPL-X v1.1 npz layout.

The official model files cannot be shipped, so `model` writes a deterministic stand-in with the same keys,
shapes, dtypes and quirks (10475 vertices, 20908 faces, 55 joints with the real kinematic tree, 400 shape
components, 486 pose correctives, dense row-stochastic J_regressor and weights, MANO hand PCA, 51 static and
79x17 dynamic landmarks, a sentinel root parent, a Fortran-ordered member and pickled object members).
The C++ tests (tests/body/parity_test.cpp) drive the three sub-commands:

  model   --out M.npz [--seed S] [--vertices V --faces F]
      writes the synthetic model (numpy only).
  forward --model M.npz --out O.npz [--seed S]
      runs smplx.create(..., model_type='smplx', ext='npz') for several configurations (hand PCA on and off,
      flat and mean hands, 10..300 betas, batches of 1..4, float32 and float64) and saves every input and
      output as c<i>_<name>, with the configuration as c<i>_use_pca etc. and the count as `num_configs`.
  reload  --model M.npz --params P.npz --out O.npz
      loads an exported parameter file (without pickle) the way a user would: the hand poses are full
      axis-angle that already include the hand mean, so smplx is created with use_pca=False and
      flat_hand_mean=True. Saves vertices and joints.

Run it with the oracle venv (scripts/setup-oracles.sh): .venv-oracles/bin/python tests/oracle/smplx_parity.py ...

smplx 0.1.28 quirks met here (and what works):
  * pip install smplx==0.1.28 needs nothing beyond numpy and torch (chumpy is only for the .pkl models), and it
    runs on numpy 1.24 as far as the npz path goes (np.bool and friends are not touched there).
  * smplx.create(FILE, ...) takes the model type from the file name's prefix, so the file must be SMPLX_*.npz.
  * The landmark weights are repeated over the constructor's batch_size, so batch_size must equal the batch
    of the inputs.
  * Even with dtype=torch.float64, v_template, shapedirs, posedirs, J_regressor and weights pass through
    float32 first (to_np's default dtype); hand PCA and landmark weights do not. The C++ float64 check feeds
    its model the same rounded values.
  * With one intra-op thread on both sides the float32 outputs agree bit for bit; with more, reduction order
    differs by a few 1e-7 m.
"""
import argparse
import sys

import numpy as np

NUM_JOINTS = 55
NUM_BODY_JOINTS = 21
SHAPE_SPACE_DIM = 300
EXPRESSION_SPACE_DIM = 100
NUM_LANDMARKS = 51

# Approximate rest positions (metres, +y up, facing +z, the body's left at +x) of the 25 body and face
# joints, so the synthetic skeleton has plausible proportions and lever arms.
BODY_JOINTS = np.array([
    [0.00, -0.35, 0.01],   # 0 pelvis
    [0.06, -0.44, 0.00],   # 1 left_hip
    [-0.06, -0.44, 0.00],  # 2 right_hip
    [0.00, -0.24, -0.01],  # 3 spine1
    [0.11, -0.82, 0.00],   # 4 left_knee
    [-0.11, -0.82, 0.00],  # 5 right_knee
    [0.00, -0.10, 0.01],   # 6 spine2
    [0.09, -1.22, -0.04],  # 7 left_ankle
    [-0.09, -1.22, -0.04],  # 8 right_ankle
    [0.00, -0.05, 0.02],   # 9 spine3
    [0.12, -1.28, 0.08],   # 10 left_foot
    [-0.12, -1.28, 0.08],  # 11 right_foot
    [0.00, 0.17, -0.01],   # 12 neck
    [0.08, 0.08, 0.00],    # 13 left_collar
    [-0.08, 0.08, 0.00],   # 14 right_collar
    [0.00, 0.26, 0.04],    # 15 head
    [0.17, 0.11, -0.02],   # 16 left_shoulder
    [-0.17, 0.11, -0.02],  # 17 right_shoulder
    [0.43, 0.09, -0.04],   # 18 left_elbow
    [-0.43, 0.09, -0.04],  # 19 right_elbow
    [0.68, 0.10, -0.04],   # 20 left_wrist
    [-0.68, 0.10, -0.04],  # 21 right_wrist
    [0.00, 0.22, 0.06],    # 22 jaw
    [0.03, 0.30, 0.09],    # 23 left_eye_smplhf
    [-0.03, 0.30, 0.09],   # 24 right_eye_smplhf
])
# Finger order within a hand: index, middle, pinky, ring, thumb (model-facts §4.2); z offset of each base.
FINGER_BASE_Z = [0.03, 0.01, -0.03, -0.01, 0.05]


def smplx_parents():
    parents = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 15, 15, 15]
    for wrist in (20, 21):
        for _finger in range(5):
            first = len(parents)
            parents += [wrist, first, first + 1]
    return np.array(parents)


def rest_joints():
    joints = np.zeros((NUM_JOINTS, 3))
    joints[:25] = BODY_JOINTS
    for hand, wrist in ((0, 20), (1, 21)):
        side = 1.0 if hand == 0 else -1.0
        for finger, base_z in enumerate(FINGER_BASE_Z):
            for segment in range(3):
                j = 25 + 15 * hand + 3 * finger + segment
                joints[j] = joints[wrist] + [side * (0.08 + 0.03 * segment), -0.01, base_z]
    return joints


def random_rows_summing_to_one(rng, rows, cols, hot_columns, tiny):
    """Dense rows: every entry a tiny positive value plus a few dominant ones, normalised to sum 1."""
    matrix = rng.uniform(0.0, tiny, size=(rows, cols))
    for r, cols_r in enumerate(hot_columns):
        matrix[r, cols_r] += rng.uniform(0.2, 1.0, size=len(cols_r))
    return matrix / matrix.sum(axis=1, keepdims=True)


def make_model(seed, num_vertices, num_faces):
    rng = np.random.default_rng(seed)
    parents = smplx_parents()
    joints = rest_joints()
    # Vertices come in contiguous blobs, one per joint, so neighbouring indices are near each other.
    owner = np.sort(rng.integers(0, NUM_JOINTS, size=num_vertices))
    v_template = joints[owner] + rng.normal(0.0, 0.03, size=(num_vertices, 3))

    # f: triangles of consecutive (hence nearby) vertices with random winding; uint32 as in the files.
    first = rng.integers(0, num_vertices - 2, size=num_faces)
    faces = np.stack([first, first + 1, first + 2], axis=1)
    flip = rng.random(num_faces) < 0.5
    faces[flip] = faces[flip][:, ::-1]

    shape_scale = 0.02 / (1.0 + np.arange(SHAPE_SPACE_DIM + EXPRESSION_SPACE_DIM) / 10.0)
    shapedirs = (rng.normal(size=(num_vertices, 3, SHAPE_SPACE_DIM + EXPRESSION_SPACE_DIM)) * shape_scale)
    posedirs = rng.normal(0.0, 0.004, size=(num_vertices, 3, (NUM_JOINTS - 1) * 9))

    members = [np.flatnonzero(owner == j) for j in range(NUM_JOINTS)]
    hot = [m[:30] if len(m) else rng.integers(0, num_vertices, size=4) for m in members]
    j_regressor = random_rows_summing_to_one(rng, NUM_JOINTS, num_vertices, hot, 1e-7)

    # Skinning weights: the owning joint dominates, its parent (or child) takes the rest.
    weights = np.zeros((num_vertices, NUM_JOINTS))
    weights[np.arange(num_vertices), owner] = rng.uniform(0.6, 1.0, size=num_vertices)
    neighbour = np.where(parents[owner] >= 0, parents[owner], 3)
    weights[np.arange(num_vertices), neighbour] += rng.uniform(0.0, 0.4, size=num_vertices)
    weights /= weights.sum(axis=1, keepdims=True)

    kintree = np.stack([parents, np.arange(NUM_JOINTS)]).astype(np.int64)
    kintree[0, 0] = np.iinfo(np.uint32).max  # the sentinel the official files carry

    def hand_pca():
        q, _ = np.linalg.qr(rng.normal(size=(45, 45)))
        return q.T * rng.uniform(0.5, 1.5, size=(45, 1))

    lmk_bary = rng.uniform(0.05, 1.0, size=(NUM_LANDMARKS, 3))
    dyn_bary = rng.uniform(0.05, 1.0, size=(79, 17, 3))
    model = {
        'v_template': v_template,
        'f': faces.astype(np.uint32),
        'shapedirs': shapedirs.astype(np.float32),
        'posedirs': posedirs.astype(np.float32),
        # Fortran order, so readers that ignore 'fortran_order' fail the parity test.
        'J_regressor': np.asfortranarray(j_regressor),
        'weights': weights,
        'kintree_table': kintree,
        'hands_componentsl': hand_pca(),
        'hands_componentsr': hand_pca(),
        'hands_meanl': rng.normal(0.0, 0.2, size=45),
        'hands_meanr': rng.normal(0.0, 0.2, size=45),
        'hands_coeffsl': rng.normal(size=(64, 45)),
        'hands_coeffsr': rng.normal(size=(64, 45)),
        'lmk_faces_idx': rng.integers(0, num_faces, size=NUM_LANDMARKS).astype(np.int64),
        'lmk_bary_coords': lmk_bary / lmk_bary.sum(axis=1, keepdims=True),
        'dynamic_lmk_faces_idx': rng.integers(0, num_faces, size=(79, 17)).astype(np.int64),
        'dynamic_lmk_bary_coords': dyn_bary / dyn_bary.sum(axis=2, keepdims=True),
        'vt': rng.uniform(size=(num_vertices + 838, 2)),
        'ft': faces.astype(np.uint32),
        # Pickled members, as in the official files; readers must skip them.
        'joint2num': np.array({'pelvis': 0, 'left_hip': 1}, dtype=object),
        'part2num': np.array({'global': 0, 'head': 15}, dtype=object),
    }
    return model


def cmd_model(args):
    model = make_model(args.seed, args.vertices, args.faces)
    np.savez(args.out, **model)


def random_inputs(rng, batch, num_betas, num_expression, hand_dim, use_pca):
    global_orient = rng.normal(0.0, 1.0, size=(batch, 3))
    global_orient[0] = 0.0  # the Rodrigues epsilon path
    if batch > 1:  # a rotation just short of pi, where axis-angle conversions get delicate
        axis = rng.normal(size=3)
        global_orient[1] = axis / np.linalg.norm(axis) * (np.pi - 1e-3)
    hand_sigma = 1.0 if use_pca else 0.3
    return {
        'betas': rng.normal(0.0, 1.0, size=(batch, num_betas)),
        'expression': rng.normal(0.0, 1.0, size=(batch, num_expression)),
        'global_orient': global_orient,
        'body_pose': rng.normal(0.0, 0.4, size=(batch, NUM_BODY_JOINTS * 3)),
        'jaw_pose': rng.normal(0.0, 0.2, size=(batch, 3)),
        'leye_pose': rng.normal(0.0, 0.2, size=(batch, 3)),
        'reye_pose': rng.normal(0.0, 0.2, size=(batch, 3)),
        'left_hand_pose': rng.normal(0.0, hand_sigma, size=(batch, hand_dim)),
        'right_hand_pose': rng.normal(0.0, hand_sigma, size=(batch, hand_dim)),
        'transl': rng.normal(0.0, 1.0, size=(batch, 3)),
    }


# (use_pca, num_pca_comps, flat_hand_mean, num_betas, num_expression_coeffs, batch, float64)
CONFIGS = [
    (True, 12, False, 10, 10, 4, False),   # GenZI's setting (reference-spec §6.1), batched
    (True, 6, True, 16, 5, 1, False),      # smplx's default PCA size, flat hands
    (False, 45, False, 300, 100, 3, False),  # full hand axis-angle over the mean; every component
    (False, 45, True, 10, 10, 2, False),   # the exported-file convention
    (True, 12, False, 10, 10, 2, True),    # float64: the same formulas to ~1e-12
]


def cmd_forward(args):
    import smplx
    import torch

    rng = np.random.default_rng(args.seed)
    out = {'num_configs': np.array(len(CONFIGS))}
    for i, (use_pca, num_pca, flat, num_betas, num_expr, batch, f64) in enumerate(CONFIGS):
        dtype = torch.float64 if f64 else torch.float32
        model = smplx.create(args.model, model_type='smplx', ext='npz', gender='neutral',
                             use_pca=use_pca, num_pca_comps=num_pca, flat_hand_mean=flat,
                             num_betas=num_betas, num_expression_coeffs=num_expr,
                             batch_size=batch, dtype=dtype)
        inputs = random_inputs(rng, batch, num_betas, num_expr, num_pca if use_pca else 45, use_pca)
        with torch.no_grad():
            output = model(**{k: torch.tensor(v, dtype=dtype) for k, v in inputs.items()},
                           return_full_pose=True)
        prefix = f'c{i}_'
        out.update({prefix + k: v for k, v in inputs.items()})
        out[prefix + 'use_pca'] = np.array(int(use_pca))
        out[prefix + 'num_pca_comps'] = np.array(num_pca)
        out[prefix + 'flat_hand_mean'] = np.array(int(flat))
        out[prefix + 'float64'] = np.array(int(f64))
        out[prefix + 'vertices'] = output.vertices.numpy()
        out[prefix + 'joints'] = output.joints.numpy()
        out[prefix + 'full_pose'] = output.full_pose.numpy()
    np.savez(args.out, **out)


def cmd_reload(args):
    import smplx
    import torch

    params = np.load(args.params, allow_pickle=False)  # the export must not need pickle
    for key in ('gender', 'model_type'):
        if params[key].dtype.kind != 'U':
            sys.exit(f'reload: {key} is stored as {params[key].dtype}, not a numpy unicode string')
    if str(params['model_type']) != 'smplx':
        sys.exit(f"reload: model_type is {params['model_type']!r}")
    batch = params['betas'].shape[0]
    expected = {'global_orient': 3, 'body_pose': 63, 'left_hand_pose': 45, 'right_hand_pose': 45,
                'jaw_pose': 3, 'leye_pose': 3, 'reye_pose': 3, 'transl': 3}
    for key, width in expected.items():
        if params[key].shape != (batch, width):
            sys.exit(f'reload: {key} has shape {params[key].shape}, expected {(batch, width)}')
    model = smplx.create(args.model, model_type='smplx', ext='npz', gender=str(params['gender']),
                         use_pca=False, flat_hand_mean=True,
                         num_betas=params['betas'].shape[1],
                         num_expression_coeffs=params['expression'].shape[1], batch_size=batch)
    names = ['betas', 'expression'] + list(expected)
    with torch.no_grad():
        output = model(**{k: torch.tensor(params[k], dtype=torch.float32) for k in names})
    np.savez(args.out, vertices=output.vertices.numpy(), joints=output.joints.numpy())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest='command', required=True)
    p = sub.add_parser('model')
    p.add_argument('--out', required=True)
    p.add_argument('--seed', type=int, default=20240)
    p.add_argument('--vertices', type=int, default=10475)
    p.add_argument('--faces', type=int, default=20908)
    p.set_defaults(run=cmd_model)
    p = sub.add_parser('forward')
    p.add_argument('--model', required=True)
    p.add_argument('--out', required=True)
    p.add_argument('--seed', type=int, default=7)
    p.set_defaults(run=cmd_forward)
    p = sub.add_parser('reload')
    p.add_argument('--model', required=True)
    p.add_argument('--params', required=True)
    p.add_argument('--out', required=True)
    p.set_defaults(run=cmd_reload)
    args = parser.parse_args()
    args.run(args)


if __name__ == '__main__':
    main()
