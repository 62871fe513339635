#!/usr/bin/python3
"""Writes the seed corpora under fuzz/corpus/<target>/: small valid inputs, mostly made by the reference
writers (numpy for .npy/.npz, the safetensors spec by hand, the project's own default config), so the
fuzzer starts from real structure. The unit tests check that every seed still parses.
Run with Debian's python3 (it has numpy): /usr/bin/python3 fuzz/make_corpus.py
"""
import io
import json
import pathlib
import shutil
import struct

import numpy as np

FUZZ = pathlib.Path(__file__).resolve().parent
CORPUS = FUZZ / "corpus"


def npy(array, version=None):
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, array, version=version, allow_pickle=False)
    return buffer.getvalue()


def npz(compressed, **arrays):
    buffer = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buffer, **arrays)
    return buffer.getvalue()


def safetensors(tensors, metadata=None, pad=True):
    header, data = {}, b""
    if metadata is not None:
        header["__metadata__"] = metadata
    for name, (dtype, shape, raw) in tensors.items():
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(raw)]}
        data += raw
    text = json.dumps(header, separators=(",", ":")).encode()
    if pad:
        text += b" " * (-len(text) % 8)
    return struct.pack("<Q", len(text)) + text + data


def records(*members):
    """The fuzz_npz_members input format: flags (1 = deflate, 2 = add ".npy"), name, data."""
    out = b""
    for name, data, flags in members:
        out += bytes([flags, len(name)]) + name + struct.pack("<H", len(data)) + data
    return out


def main():
    object_member = io.BytesIO()
    np.lib.format.write_array(object_member, np.array({"pelvis": 0}, dtype=object), allow_pickle=True)
    seeds = {
        "parse_npy": {
            "f4_vector.npy": npy(np.arange(4, dtype="<f4")),
            "f8_fortran.npy": npy(np.asfortranarray(np.arange(6, dtype="<f8").reshape(2, 3))),
            "u4_faces.npy": npy(np.array([[0, 1, 2], [2, 3, 4294967295]], dtype="<u4")),
            "i8_scalar.npy": npy(np.array(-7, dtype="<i8")),
            "b1.npy": npy(np.array([True, False, True])),
            "f2_empty.npy": npy(np.zeros((0, 3), dtype="<f2")),
            "u1_v2.npy": npy(np.arange(5, dtype="|u1"), version=(2, 0)),
            "i2_v3.npy": npy(np.arange(3, dtype="<i2"), version=(3, 0)),
        },
        "parse_npz": {
            "stored.npz": npz(False, a=np.arange(3, dtype="<f8"), f=np.array([[0, 1, 2]], dtype="<u4")),
            "deflated.npz": npz(True, v=np.asfortranarray(np.ones((2, 3), dtype="<f4")), flag=np.array(True)),
            "pickled.npz": npz(False, x=np.zeros(2, dtype="<i4"), joint2num=np.array({"pelvis": 0}, dtype=object)),
        },
        "npz_members": {
            "stored_pair.bin": records((b"a", npy(np.arange(3, dtype="<f8")), 2), (b"f", npy(np.ones((2, 3), dtype="<u4")), 2)),
            "deflated_fortran.bin": records((b"v", npy(np.asfortranarray(np.arange(6, dtype="<f4").reshape(2, 3))), 3)),
            "pickled_and_text.bin": records((b"joint2num", object_member.getvalue(), 2), (b"notes.txt", b"hello", 1),
                                            (b"x", npy(np.array(True)), 3)),
        },
        "safetensors_header": {
            "one_f32.safetensors": safetensors({"w": ("F32", [2], struct.pack("<2f", 1.0, -2.0))}, {"format": "pt"}),
            "mixed_unaligned.safetensors": safetensors(
                {"ids": ("I64", [1, 2], struct.pack("<2q", 0, 1)), "h": ("F16", [3], b"\x00\x3c" * 3),
                 "b": ("BF16", [], b"\x80\x3f"), "m": ("BOOL", [0], b"")},
                {"note": "unaligned"}, pad=False),
            "empty.safetensors": safetensors({}),
        },
        "config": {
            "default.yaml": (FUZZ.parent / "configs" / "default.yaml").read_bytes(),
            "overrides.yaml": b"seed: 3\nviews:\n  max_views: 8\nrender:\n  bg_color: [1, 1, 1, 1]\n",
            "nulls.yaml": b"render:\n  pt_light_position: [0.0, 1.0, 2.0]\nscene:\n  up: z\n",
        },
    }
    for target, files in seeds.items():
        folder = CORPUS / target
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        for name, data in files.items():
            (folder / name).write_bytes(data)
        print(target, len(files), "seeds,", sum(len(d) for d in files.values()), "bytes")


if __name__ == "__main__":
    main()
