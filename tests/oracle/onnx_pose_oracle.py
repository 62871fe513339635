"""Golden data for genzi's ONNX top-down pose backend (tests/pose2d/onnx_top_down_test.cpp).

Usage: onnx_pose_oracle.py OUT_DIR

Two tiny random top-down models with an input of 1 x 3 x 64 x 48 (H x W), exported with torch.onnx.export at
opset 11 (OpenCV 4.6's importer reads it):
  * simcc.onnx: 17 keypoints, outputs simcc_x [1, 17, 96] and simcc_y [1, 17, 128] (split ratio 2);
  * heatmap.onnx: 26 keypoints, output heatmaps [1, 26, 16, 12].
Each runs in onnxruntime on one fixed input; OUT_DIR/manifest.json lists the raw float32 files of the input,
the outputs and the keypoints that mmpose's decoders give for a fixed box (re-implemented here in numpy, the
formulas in src/genzi/pose2d/mmpose_codec.h).
"""
import json
import os
import sys

import numpy as np
import onnxruntime
import torch

INPUT_H, INPUT_W = 64, 48
SPLIT = 2.0
BOX = [30.0, 20.0, 90.0, 140.0]  # x0, y0, x1, y1


class Backbone(torch.nn.Module):
    def __init__(self, keypoints):
        super().__init__()
        self.conv1 = torch.nn.Conv2d(3, 8, 3, stride=2, padding=1)
        self.conv2 = torch.nn.Conv2d(8, 16, 3, stride=2, padding=1)
        self.head = torch.nn.Conv2d(16, keypoints, 1)

    def forward(self, x):
        return self.head(torch.relu(self.conv2(torch.relu(self.conv1(x)))))  # [1, K, 16, 12]


class SimccModel(torch.nn.Module):
    def __init__(self, keypoints):
        super().__init__()
        self.backbone = Backbone(keypoints)
        features = (INPUT_H // 4) * (INPUT_W // 4)
        self.to_x = torch.nn.Linear(features, int(INPUT_W * SPLIT))
        self.to_y = torch.nn.Linear(features, int(INPUT_H * SPLIT))

    def forward(self, x):
        f = self.backbone(x).flatten(2)
        return self.to_x(f), self.to_y(f)


class HeatmapModel(torch.nn.Module):
    def __init__(self, keypoints):
        super().__init__()
        self.backbone = Backbone(keypoints)

    def forward(self, x):
        return self.backbone(x)


def save(out_dir, name, array):
    array = np.ascontiguousarray(array, dtype=np.float32)
    array.tofile(os.path.join(out_dir, name))
    return {"file": name, "shape": list(array.shape)}


def crop_of(box):
    center = np.array([(box[0] + box[2]) * 0.5, (box[1] + box[3]) * 0.5])
    w, h = (box[2] - box[0]) * 1.25, (box[3] - box[1]) * 1.25
    aspect = INPUT_W / INPUT_H
    if w > h * aspect:
        h = w / aspect
    else:
        w = h * aspect
    return center, np.array([w, h])


def to_image(uv, center, size):
    return uv / np.array([INPUT_W, INPUT_H]) * size + center - size / 2


def decode_simcc(simcc_x, simcc_y, box, mode):
    center, size = crop_of(box)
    locs = np.stack([simcc_x.argmax(-1), simcc_y.argmax(-1)], axis=-1).astype(np.float64)
    mx, my = simcc_x.max(-1), simcc_y.max(-1)
    vals = np.minimum(mx, my) if mode == "min" else 0.5 * (mx + my)
    locs[vals <= 0] = -1
    return to_image(locs / SPLIT, center, size), vals


def decode_heatmaps(maps, box):
    center, size = crop_of(box)
    k_count, h, w = maps.shape
    flat = maps.reshape(k_count, -1)
    idx, vals = flat.argmax(-1), flat.max(-1)
    locs = np.stack([idx % w, idx // w], axis=-1).astype(np.float64)
    locs[vals <= 0] = -1
    for k in range(k_count):
        x, y = locs[k].astype(int)
        dx = maps[k, y, x + 1] - maps[k, y, x - 1] if (1 < x < w - 1 and 0 < y < h) else 0.0
        dy = maps[k, y + 1, x] - maps[k, y - 1, x] if (1 < y < h - 1 and 0 < x < w) else 0.0
        locs[k] += np.sign([dx, dy]) * 0.25
    locs = locs * np.array([INPUT_W / w, INPUT_H / h])
    return to_image(locs, center, size), vals


def export(model, path, names):
    dummy = torch.zeros(1, 3, INPUT_H, INPUT_W)
    torch.onnx.export(model, dummy, path, opset_version=11, input_names=["input"], output_names=names)


def main():
    out_dir = sys.argv[1]
    os.makedirs(out_dir, exist_ok=True)
    torch.manual_seed(7)
    rng = np.random.default_rng(11)
    # A crop-like input: smooth structure plus noise, already normalised.
    y, x = np.mgrid[0:INPUT_H, 0:INPUT_W]
    base = np.stack([np.sin(x / 7.0), np.cos(y / 9.0), np.sin((x + y) / 11.0)])
    crop = (base + 0.3 * rng.standard_normal((3, INPUT_H, INPUT_W)))[None].astype(np.float32)

    manifest = {"input": save(out_dir, "input.bin", crop), "box": BOX, "input_width": INPUT_W,
                "input_height": INPUT_H}

    simcc = SimccModel(17).eval()
    export(simcc, os.path.join(out_dir, "simcc.onnx"), ["simcc_x", "simcc_y"])
    sx, sy = onnxruntime.InferenceSession(os.path.join(out_dir, "simcc.onnx"),
                                          providers=["CPUExecutionProvider"]).run(None, {"input": crop})
    kp_min, score_min = decode_simcc(sx[0], sy[0], BOX, "min")
    kp_mean, score_mean = decode_simcc(sx[0], sy[0], BOX, "mean")
    manifest["simcc"] = {
        "model": "simcc.onnx",
        "simcc_x": save(out_dir, "simcc_x.bin", sx),
        "simcc_y": save(out_dir, "simcc_y.bin", sy),
        "keypoints_min": save(out_dir, "simcc_keypoints_min.bin", np.concatenate([kp_min, score_min[:, None]], 1)),
        "keypoints_mean": save(out_dir, "simcc_keypoints_mean.bin", np.concatenate([kp_mean, score_mean[:, None]], 1)),
    }

    heatmap = HeatmapModel(26).eval()
    export(heatmap, os.path.join(out_dir, "heatmap.onnx"), ["heatmaps"])
    (maps,) = onnxruntime.InferenceSession(os.path.join(out_dir, "heatmap.onnx"),
                                           providers=["CPUExecutionProvider"]).run(None, {"input": crop})
    kp, score = decode_heatmaps(maps[0], BOX)
    manifest["heatmap"] = {
        "model": "heatmap.onnx",
        "heatmaps": save(out_dir, "heatmaps.bin", maps),
        "keypoints": save(out_dir, "heatmap_keypoints.bin", np.concatenate([kp, score[:, None]], 1)),
    }
    with open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)


if __name__ == "__main__":
    main()
