#!/usr/bin/python3
"""Writes the small numpy-made fixtures that tests/core/{npy,npz}_test.cpp read from tests/data/core/.

They prove that files written by numpy itself (not only by genzi) are read correctly: Fortran order, an
SMPL-X-like npz with pickled object members, stored (np.savez) and deflated (np.savez_compressed).
The values are formulas the tests recompute, so the fixtures hold no magic numbers.
Run with Debian's python3 (it has numpy): /usr/bin/python3 tests/oracle/make_format_fixtures.py
"""
import pathlib

import numpy as np

OUT = pathlib.Path(__file__).resolve().parents[1] / "data" / "core"


def smplx_like():
    # Same key names, dtypes and orders as the official SMPLX_*.npz, at toy sizes (5 vertices, 4 joints).
    v = np.arange(15, dtype=np.float64).reshape(5, 3) * 0.25 - 1.0
    kintree = np.array([[4294967295, 0, 1, 1], [0, 1, 2, 3]], dtype=np.uint32)
    return {
        "v_template": np.asfortranarray(v),
        "f": np.array([[0, 1, 2], [2, 3, 4]], dtype=np.uint32),
        "kintree_table": kintree,
        "shapedirs": np.asfortranarray(np.arange(30, dtype=np.float64).reshape(5, 3, 2) / 8.0),
        "hands_meanl": np.linspace(-1.0, 1.0, 6).astype(np.float32),
        "joint2num": np.array({"pelvis": 0, "left_hip": 1}, dtype=object),
        "part2num": np.array([{"body": 0}, None], dtype=object),
    }


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    a = np.asfortranarray(np.arange(24, dtype="<f8").reshape(2, 3, 4) * 0.5)
    assert a.flags.f_contiguous and not a.flags.c_contiguous
    np.save(OUT / "numpy_fortran_f8.npy", a)
    np.savez_compressed(OUT / "smplx_like_deflated.npz", **smplx_like())
    np.savez(OUT / "smplx_like_stored.npz", **smplx_like())
    for p in sorted(OUT.glob("*.np[yz]")):
        print(p.name, p.stat().st_size, "bytes")


if __name__ == "__main__":
    main()
