# Run by Blender's Python (scripts/blender-check.sh starts it): does Blender open what genzi exports?
#   blender -b --factory-startup --python-exit-code 1 --python scripts/blender-check.py -- RESULT_DIR
# RESULT_DIR is a result folder (a run's results/rank_00/). Checks, against its human.obj (the fitted mesh, world
# frame, +z up, metres):
#   scene_with_human.glb  Blender's own glTF importer reads it; the node "human" (src/genzi/pipeline/results.cpp) is a
#                         mesh with human.obj's vertex count and, in Blender's world frame, human.obj's bounds
#                         within 1 mm;
#   smplx_blender.npz     numpy reads it without pickles and it holds what the SMPL-X Blender add-on's
#                         "Add animation" import reads (src/genzi/body/export.h, write_blender_animation_npz).
# Prints one line per check and exits 1 listing every failure.
import os
import sys
import time

import bpy
import numpy as np

# Debian 12 pairs Blender 3.4.1 with numpy 1.24, which removed the np.bool alias that 3.4's glTF importer still
# uses: every mesh import fails with "module 'numpy' has no attribute 'bool'" (KhronosGroup/glTF-Blender-IO#1844,
# fixed in Blender 3.5). Restoring the alias lets the importer run its default path, which is what is being checked.
if "bool" not in np.__dict__:
    np.bool = bool

HUMAN_NODE = "human"
TOLERANCE_M = 1e-3
NUM_SMPLX_JOINTS = 55  # the add-on's poses: 55 joints x 3 axis-angle values
GENDERS = ("neutral", "male", "female")

failures = []


def check(ok, message):
    print(f"blender-check: {'ok  ' if ok else 'FAIL'} {message}")
    if not ok:
        failures.append(message)
    return ok


def read_obj_vertices(path):
    vertices = []
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if line.startswith("v "):
                fields = line.split()
                if len(fields) < 4:
                    raise ValueError(f"{path}:{number}: a 'v' line needs x y z, got {line.strip()!r}")
                vertices.append([float(x) for x in fields[1:4]])
    if not vertices:
        raise ValueError(f"{path}: no 'v' lines")
    return np.array(vertices)


def bounds_text(lo, hi):
    return "[" + ", ".join(f"{a:.4f}..{b:.4f}" for a, b in zip(lo, hi)) + "]"


def check_glb(glb, obj):
    expected = read_obj_vertices(obj)
    # factory-startup still gives the default cube, camera and light; an empty scene leaves only what the file holds.
    bpy.ops.wm.read_factory_settings(use_empty=True)
    start = time.monotonic()
    result = bpy.ops.import_scene.gltf(filepath=glb)
    if not check(result == {"FINISHED"}, f"{glb}: Blender's glTF importer reads it (returned {result}, expected {{'FINISHED'}})"):
        return
    print(f"blender-check: imported in {time.monotonic() - start:.1f} s: {len(bpy.data.objects)} objects, "
          f"{len(bpy.data.meshes)} meshes, {len(bpy.data.images)} images")
    # Blender names objects after glTF nodes, adding ".001" on a clash, so an exact name is the node genzi wrote.
    human = bpy.data.objects.get(HUMAN_NODE)
    if not check(human is not None and human.type == "MESH",
                 f"{glb}: a mesh object named {HUMAN_NODE!r} "
                 f"(objects: {sorted(o.name for o in bpy.data.objects)[:20]})"):
        return
    mesh = human.data
    check(len(mesh.vertices) == len(expected),
          f"{glb}: {HUMAN_NODE!r} has {len(mesh.vertices)} vertices, {obj} has {len(expected)}")
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    world = np.array(human.matrix_world)
    co = co @ world[:3, :3].T + world[:3, 3]
    # genzi writes world (x, y, z) as glTF (x, z, -y) and Blender reads glTF (x, y, z) as (x, -z, y): Blender's frame
    # is genzi's world frame, the OBJ's.
    lo, hi = co.min(axis=0), co.max(axis=0)
    want_lo, want_hi = expected.min(axis=0), expected.max(axis=0)
    error = max(np.abs(lo - want_lo).max(), np.abs(hi - want_hi).max())
    check(error <= TOLERANCE_M,
          f"{glb}: {HUMAN_NODE!r} world bounds {bounds_text(lo, hi)} m vs {obj} {bounds_text(want_lo, want_hi)} m "
          f"(off by {error * 1000:.3f} mm, at most {TOLERANCE_M * 1000:.0f} mm)")


def check_npz(path):
    try:
        data = np.load(path, allow_pickle=False)
    except Exception as error:  # numpy raises several types for a broken archive
        check(False, f"{path}: numpy cannot read it without pickles: {error}")
        return
    keys = sorted(data.files)
    missing = [k for k in ("trans", "poses", "betas", "gender", "mocap_frame_rate") if k not in keys]
    if not check(not missing, f"{path}: has trans, poses, betas, gender, mocap_frame_rate (keys: {keys})"):
        return
    trans, poses, betas = data["trans"], data["poses"], data["betas"]
    frames = poses.shape[0] if poses.ndim == 2 else -1
    check(poses.ndim == 2 and poses.shape[1] == NUM_SMPLX_JOINTS * 3 and frames >= 1,
          f"{path}: poses is (frames, {NUM_SMPLX_JOINTS * 3}), got {poses.shape}")
    check(trans.shape == (frames, 3), f"{path}: trans is ({frames}, 3) like poses' frames, got {trans.shape}")
    check(betas.ndim == 1 and betas.shape[0] >= 10, f"{path}: betas is (num_betas >= 10,), got {betas.shape}")
    for name, array in (("trans", trans), ("poses", poses), ("betas", betas)):
        check(array.dtype.kind == "f" and bool(np.isfinite(array).all()),
              f"{path}: {name} is finite floats, got dtype {array.dtype}")
    gender = data["gender"]
    check(gender.shape == () and gender.dtype.kind == "U" and str(gender) in GENDERS,
          f"{path}: gender is a string scalar in {GENDERS}, got {gender!r}")
    rate = data["mocap_frame_rate"]
    check(rate.shape == () and rate.dtype.kind == "f" and float(rate) > 0,
          f"{path}: mocap_frame_rate is a positive scalar, got {rate!r}")


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(args) != 1:
        print("blender-check: usage: blender -b --python scripts/blender-check.py -- RESULT_DIR", file=sys.stderr)
        sys.exit(2)
    result = args[0]
    paths = {name: os.path.join(result, name) for name in ("scene_with_human.glb", "human.obj", "smplx_blender.npz")}
    absent = [p for p in paths.values() if not os.path.isfile(p)]
    if absent:
        print(f"blender-check: {result} is not a genzi result folder: missing {absent}", file=sys.stderr)
        sys.exit(2)
    print(f"blender-check: Blender {bpy.app.version_string}, numpy {np.__version__}, on {result}")
    check_glb(paths["scene_with_human.glb"], paths["human.obj"])
    check_npz(paths["smplx_blender.npz"])
    if failures:
        print(f"blender-check: {len(failures)} check(s) failed:", file=sys.stderr)
        for message in failures:
            print(f"  {message}", file=sys.stderr)
        sys.exit(1)
    print("blender-check: all checks passed")


main()
