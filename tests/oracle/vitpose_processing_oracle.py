"""Golden data for genzi's re-implementation of transformers' VitPoseImageProcessor (tests/pose2d).

Usage: vitpose_processing_oracle.py OUT_DIR

Writes into OUT_DIR, all arrays as raw little-endian binaries described by manifest.json:
  * preprocessing cases: a fixed uint8 RGB image, COCO boxes (x, y, w, h), the processor's warp matrix per box
    and its pixel_values [N, 3, H, W] float32. One case uses the default processor, one a processor saved with
    save_pretrained (its preprocessor_config.json is in OUT_DIR/<case>/) with another size, mean and std.
  * post-processing cases: fixed random heatmaps [1, K, h, w] float32 and a box, with
    post_process_pose_estimation's keypoints [K, 2] and scores [K] for kernel sizes 11 and 3.
"""
import json
import os
import sys

import numpy as np
import torch
from transformers import VitPoseImageProcessor
from transformers.models.vitpose.image_processing_vitpose import box_to_center_and_scale, get_warp_matrix


def save(out_dir, name, array):
    array = np.ascontiguousarray(array)
    array.tofile(os.path.join(out_dir, name))
    return {"file": name, "dtype": str(array.dtype), "shape": list(array.shape)}


def smooth_image(rng, height, width):
    # Gradients plus noise: interpolation errors show up, and no region is flat.
    y, x = np.mgrid[0:height, 0:width]
    base = np.stack([x * 255.0 / width, y * 255.0 / height, (x + y) * 127.0 / (width + height)], axis=-1)
    noise = rng.integers(0, 60, size=(height, width, 3))
    return np.clip(base + noise, 0, 255).astype(np.uint8)


def preprocessing_case(out_dir, name, processor, image, boxes):
    case_dir = os.path.join(out_dir, name)
    os.makedirs(case_dir, exist_ok=True)
    processor.save_pretrained(case_dir)
    result = processor(images=[image], boxes=[boxes], return_tensors="np")
    size = (processor.size["width"], processor.size["height"])
    matrices = []
    for box in boxes:
        center, scale = box_to_center_and_scale(box, image_width=size[0], image_height=size[1])
        matrices.append(get_warp_matrix(0, center * 2.0, np.array(size) - 1.0, scale * 200.0))
    return {
        "name": name,
        "config_dir": name,
        "image": save(out_dir, name + "_image.bin", image),
        "boxes": boxes,
        "matrices": save(out_dir, name + "_matrices.bin", np.stack(matrices).astype(np.float32)),
        "pixel_values": save(out_dir, name + "_pixel_values.bin", result["pixel_values"].astype(np.float32)),
    }


class Outputs:
    def __init__(self, heatmaps):
        self.heatmaps = heatmaps


def random_heatmaps(rng, num_keypoints, height, width):
    y, x = np.mgrid[0:height, 0:width]
    maps = np.zeros((1, num_keypoints, height, width), dtype=np.float32)
    for k in range(num_keypoints):
        cx, cy = rng.uniform(-1, width), rng.uniform(-1, height)
        if k == 1:
            cx, cy = 0.0, height - 1.0  # peak on the border: edge padding in the refinement
        sigma = rng.uniform(1.5, 3.0)
        peak = rng.uniform(0.2, 1.0)
        blob = peak * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * sigma**2))
        maps[0, k] = blob + rng.normal(0, 0.01, size=(height, width))
    maps[0, 3] = -np.abs(maps[0, 3]) - 0.01  # no positive response: the processor's -1 coordinates
    return maps


def postprocessing_case(out_dir, name, rng, num_keypoints, height, width, box, kernel):
    processor = VitPoseImageProcessor()
    heatmaps = random_heatmaps(rng, num_keypoints, height, width)
    results = processor.post_process_pose_estimation(
        Outputs(torch.from_numpy(heatmaps)), boxes=[[box]], kernel_size=kernel
    )
    pose = results[0][0]
    return {
        "name": name,
        "box": box,
        "kernel_size": kernel,
        "heatmaps": save(out_dir, name + "_heatmaps.bin", heatmaps),
        "keypoints": save(out_dir, name + "_keypoints.bin", pose["keypoints"].numpy().astype(np.float32)),
        "scores": save(out_dir, name + "_scores.bin", pose["scores"].numpy().astype(np.float32)),
    }


def main():
    out_dir = sys.argv[1]
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(20261214)
    image = smooth_image(rng, 240, 320)
    boxes = [[40.3, 30.7, 100.1, 150.9], [250.0, 100.0, 120.0, 60.0], [-20.5, -10.25, 90.0, 300.0]]
    default = VitPoseImageProcessor()
    custom = VitPoseImageProcessor(size={"height": 160, "width": 120}, image_mean=[0.5, 0.4, 0.3],
                                   image_std=[0.25, 0.2, 0.3])
    manifest = {
        "preprocessing": [
            preprocessing_case(out_dir, "default", default, image, boxes),
            preprocessing_case(out_dir, "custom", custom, image, boxes[:2]),
        ],
        "postprocessing": [
            postprocessing_case(out_dir, "k11", rng, 17, 64, 48, [40.3, 30.7, 100.1, 150.9], 11),
            postprocessing_case(out_dir, "k3", rng, 26, 64, 48, [250.0, 100.0, 120.0, 60.0], 3),
        ],
    }
    with open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)


if __name__ == "__main__":
    main()
